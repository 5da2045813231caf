"""The bottom layer: what every other package may use and which uses none of them.

The exception family (:mod:`~qp_psdapf.core.exceptions`), the names of the scene's
bodies, geoms and sites (:mod:`~qp_psdapf.core.names`), the one rotation helper
(:mod:`~qp_psdapf.core.rotations`), reading outside text files and their cells
(:mod:`~qp_psdapf.core.text`) and atomic writes (:mod:`~qp_psdapf.core.atomic`).
"""
