"""Closed-loop control ([S08] Alg. 1 exploration, servoing, [M07] homing, goto) over any :class:`imgnav.robot.Robot`.

Nothing here imports the simulator (an import-linter contract): the loops see only the robot
interface and the robot model.
"""
