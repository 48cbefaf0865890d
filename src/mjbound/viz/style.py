"""Colours shared by videos and figures: each leg drawn as the model's materials."""

#: RGB of the model's back_leg and front_leg materials.
LEG_RGB = {"back": (51, 115, 204), "front": (64, 178, 89)}
LEG_HEX = {leg: "#%02x%02x%02x" % rgb for leg, rgb in LEG_RGB.items()}
