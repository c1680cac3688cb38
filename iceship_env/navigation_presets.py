"""Condition presets of ``PackIceNavigation-v0``: the ice, its features, the channel.

``gym.make("PackIceNavigation-v0", preset="calm" | "moderate" | "severe")``; ``"moderate"``
is the default. The ship crosses a goal line 1 km ahead along a channel 150 m wide (world
+x, y in [25, 175] m of the 200 m periodic width, the window's y seam 25 m outside either
bank). The ice between is heterogeneous: the background pack of the preset, and per 200 m
tile (:class:`sim.ice.tile_features.FeatureTiles`) a dense band of bounded width (a strip of
close ice that can be gone around) and a lead along the route (open water that can be
followed), each present with the preset's probability, and the plain tiles' leads across
the route. The table (docs/navigation.md):

========  ==========  =======  ===========  ===========  ====================  ===========
preset    C [-]       H [m]    D [m]        band C [-]   band x, y [m]         lead [m]
========  ==========  =======  ===========  ===========  ====================  ===========
calm      0.3-0.45    0.4-0.6  10, 15       0.7 (p 0.4)  20-40 x 40-70         15-30 (0.4)
moderate  0.45-0.6    0.6-0.8  10, 15       0.8 (p 0.5)  20-50 x 40-80         12-25 (0.4)
severe    0.55-0.65   0.8-1.2  5-25 (FSD)   0.72 (p 0.6) 20-50 x 40-80         10-20 (0.4)
========  ==========  =======  ===========  ===========  ====================  ===========

Sources of the ranges. Concentrations: WMO Sea-Ice Nomenclature (WMO-No. 259): open pack
4/10-6/10, close pack 7/10-8/10: the background is open pack, the bands close pack.
Thicknesses: the same nomenclature's stages, thin first-year ice 0.3-0.7 m, medium
first-year 0.7-1.2 m. Floe sizes: small floes 20-100 m and ice cakes below 20 m (WMO); the
size distribution N(>D) ~ D^-2 of broken pack (Rothrock & Thorndike 1984, J. Geophys. Res.
89(C4); Toyota et al. 2006, Geophys. Res. Lett. 33, for floes of 2-100 m in the marginal
ice zone) for the severe preset (:class:`sim.FloeDistribution`, 4 classes, thickness
classes 0.8, 1.0, 1.2 m). Lead widths: leads follow a power-law width distribution from ~1
m to kilometres (Marcq & Weiss 2012, The Cryosphere 6:143-156; Wernecke & Kaleschke 2015,
The Cryosphere 9:1955-1968), most of them narrow; the 10-30 m leads here are the ones a
100 m x 20 m ship can follow. A WMO "strip" of pack ice is up to ~1 km wide; the bands
here are scaled to the 200 m window (a band that a ship can see round on its 200 m map).
The current is along the channel (0-0.1 m/s; sea-ice drift is ~2 % of the wind speed),
so the features, which drift with the ice, stay inside the channel. The baselines' speed
through the water (``NAVIGATION_SPEEDS``) is that of the transit presets' commands
(POLARIS, MSC.1/Circ.1519: 3 kn at elevated operational risk).
"""

from __future__ import annotations

import math

from sim.ice.tile_features import FeatureTiles

from .presets import Preset
from .transit_presets import window_preset

DEFAULT_NAVIGATION_PRESET = "moderate"
#: (length along x, width) of the DEM window [m]: the map reaches 200 m ahead of midship,
#: the channel of 150 m and 25 m beyond each bank fit the periodic width.
NAVIGATION_WINDOW = (400.0, 200.0)
#: (y lo, y hi) of the channel's banks in the window [m].
NAVIGATION_CHANNEL = (25.0, 175.0)
#: The goal line's distance ahead of the start [m].
NAVIGATION_GOAL_DISTANCE = 1000.0
#: The baselines' speed over ground to hold per preset [m/s].
NAVIGATION_SPEEDS = {"calm": 2.0, "moderate": 1.5, "severe": 1.0}
_ALONG = (0.0, 0.0)  # the drift runs along the channel


def _tiles(
    p_band: float, band_c: float, band_x: tuple, band_y: tuple, lead_w: tuple
) -> FeatureTiles:
    lo, hi = NAVIGATION_CHANNEL
    return FeatureTiles(
        length=200.0,
        lead_probability=0.2,  # a lead across the route at a tile's lower edge
        lead_width=(5.0, 15.0),
        feature_y=(lo + 20.0, hi - 20.0),
        patch_probability=p_band,
        patch_length=band_x,
        patch_width=band_y,
        patch_concentration=band_c,
        channel_lead_probability=0.4,
        channel_lead_width=lead_w,
    )


#: The tiles of each preset.
NAVIGATION_TILES: dict[str, FeatureTiles] = {
    "calm": _tiles(0.4, 0.7, (20.0, 40.0), (40.0, 70.0), (15.0, 30.0)),
    "moderate": _tiles(0.5, 0.8, (20.0, 50.0), (40.0, 80.0), (12.0, 25.0)),
    # the size distribution's packer does not reach 0.8 in every band (0.77-0.80 failed)
    "severe": _tiles(0.6, 0.72, (20.0, 50.0), (40.0, 80.0), (10.0, 20.0)),
}

#: The ice and drift of each preset (the keyword arguments of ``PackIceShipEnv``'s presets).
NAVIGATION_PRESETS: dict[str, Preset] = {
    level: window_preset(level, (0.0, 0.1), _ALONG, (0.0, 0.0), c, NAVIGATION_WINDOW)
    for level, c in (("calm", (0.3, 0.45)), ("moderate", (0.45, 0.6)), ("severe", (0.55, 0.65)))
}

#: The start heading's range from the channel axis [rad] (the transit's commanded course).
NAVIGATION_HEADING_RANGE = (-math.radians(5.0), math.radians(5.0))
