"""Localisation over the map ([S08] II-D, [M07] Eq. 4): retrieval, verification, sequences."""
