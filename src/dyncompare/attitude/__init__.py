"""The attitude seam: MRPs (BSM), quaternions (MuJoCo) and their comparison."""

from .mrp import (
    dcm_to_quaternion,
    mrp_shadow,
    mrp_to_dcm,
    mrp_to_quaternion,
    mrp_rate_matrix,
    principal_angle_between,
    quaternion_to_dcm,
    quaternion_to_mrp,
    relative_principal_angle,
    skew,
)

__all__ = [
    "dcm_to_quaternion",
    "mrp_shadow",
    "mrp_to_dcm",
    "mrp_to_quaternion",
    "mrp_rate_matrix",
    "principal_angle_between",
    "quaternion_to_dcm",
    "quaternion_to_mrp",
    "relative_principal_angle",
    "skew",
]
