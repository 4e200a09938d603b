"""The user's own robot model on Drake: parse it (:mod:`.parse`), derive the template from it
(:mod:`.derivation`), and fly the full multibody robot with the appendage attached
(:mod:`.full_plant`, :mod:`.full_flight`)."""
