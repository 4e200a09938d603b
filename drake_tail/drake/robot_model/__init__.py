"""The user's own robot model on Drake: parse it (:mod:`.parse`), derive the template from it
(:mod:`.derivation`), and fly the full multibody robot with the appendage attached
(:mod:`.full_plant`; the planar flight :mod:`.full_flight` through :mod:`.template_view`, the 3D
maneuvers :mod:`.full_spatial`)."""

__all__ = []
