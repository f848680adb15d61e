"""The default scenario scaled down: a 4 mm × 3 mm raster of four lines (a few hundred cycles)."""

SMALL = {"raster": {"arc_width": 0.003, "axial_length": 0.004}}
