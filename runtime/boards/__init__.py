"""The robot's serial boards: the wire format, the drivers and the device emulators."""
