"""The ship: the disk-built hull and the moored or free vessel.

The ship: the disk-built hull (`hull`) and the moving vessel with its mooring and
thrusters (`vessel`).
"""
