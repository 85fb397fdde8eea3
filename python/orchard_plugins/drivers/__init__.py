"""Device drivers over pyserial (byte codecs and kinematics from the C++ core).

- :mod:`.rplidar`: RPLIDAR A1 (``RplidarA1``, ``LidarParams``, ``Revolution``)
- :mod:`.stm32_base`: STM32 chassis (``Stm32Base``, ``BaseParams``, ``OdomState``)
- :mod:`.emulators`: both devices emulated on pseudo-terminals, with fault injection
- :mod:`.worker`: the background thread helper (``Worker``) the drivers and emulators share
"""
