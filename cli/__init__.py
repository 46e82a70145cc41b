"""The ``imgnav`` command line (installed as the ``imgnav_cli`` package)."""
