"""The topological map ([S08] II-C/D, [M07] III): features, relative poses, builders, drawing."""
