"""The ship: the disk-built hull and the moored or free vessel.

The ship: the disk-built hull (`hull`) and the moving vessel (`vessel`) with its mooring
(`mooring`), thrusters (`thrusters`) and propeller and rudder (`propulsion`); open-water
manoeuvres of the free ship (`manoeuvre`).
"""
