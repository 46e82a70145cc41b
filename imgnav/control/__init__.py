"""Closed-loop control: the robot interface, exploration ([S08] Alg. 1), servoing and homing ([M07])."""
