"""The campaign specification (YAML schema), validated with pydantic.

A campaign fixes a *scene* (numerics and physical constants; every key defaults to the paper's
value) and a *grid* over the dimensionless groups of Di Vaira et al. (2023) — or physical knobs —
expanded into Bernoulli trials. See ``campaigns/*.yaml`` and the README for examples.
"""
from .axes import (  # noqa: F401
    AXES,
    AXIS_DEFAULTS,
    AXIS_RANGES,
    EXCLUSIVE,
    FIDELITIES,
    GROUP_AXES,
    HYDRODYNAMIC_RADII,
    WALLS,
    KNOB_AXES,
    MODELS,
    in_range,
    range_text,
)
from .models import (  # noqa: F401
    AxisValue,
    CampaignSpec,
    DEMSpec,
    DLVOSpec,
    FunctionOf,
    RangeNum,
    RangeStep,
    RidgeSpec,
    SAMPLING_MODES,
    SLUG,
    SamplingPhi,
    SamplingSpec,
    SceneSpec,
    SyntheticSpec,
    range_problem,
)
from .adaptive import (  # noqa: F401
    allowed_phis,
    is_adaptive,
)
from .parse import (  # noqa: F401
    dim_name,
    dims,
    grid_values,
    load_campaign,
    parse_campaign,
)
from .scene_diff import (  # noqa: F401
    scene_differences,
    text_hash,
)
