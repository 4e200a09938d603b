"""drake-tail: the planar body + tail / reaction-wheel template of

    "On Quadruped Attitude Dynamics and Control Using Reaction Wheels and Tails"

as a Drake systems-framework model. See the README for the map from the paper to the modules.
"""

from drake_tail.model.params import (
           ParameterError,
           TemplateParams,
           load_params_yaml,
           paper_preset,
           paper_tail,
           paper_wheel,
)

__version__ = "0.1.0"

__all__ = ["ParameterError", "TemplateParams", "load_params_yaml", "paper_preset", "paper_tail",
           "paper_wheel", "__version__"]
