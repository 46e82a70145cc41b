"""A small indoor simulator with ground truth: worlds, a ray-cast pan-tilt camera, a noisy robot.

Pure: worlds come in as values (``imgnav.adapters.config_files`` reads the files), randomness
as an explicit ``numpy.random.Generator``; nothing here touches files, clocks or ports.
"""
