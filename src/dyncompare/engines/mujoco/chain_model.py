"""MuJoCo side of a hinged chain: nested hinge bodies generated from a
:class:`~dyncompare.spacecraft.chain.HingedChain` (scenarioCompareFlexPanels).

Segment ``i`` is a child body of segment ``i - 1`` (segment 0 of the given parent, the
hub): segment 0 sits at ``r_HB_B`` rotated by ``[HB]^T``, every further segment at local
``(-2 d, 0, 0)`` of its parent. Each has one hinge joint about its local ``y`` at its
origin (the hinge point) with ``stiffness = k``, ``damping = c``, ``springref = 0``, and
its inertial at local ``(-d, 0, 0)`` with the segment tensor (the body frame is the
segment frame ``S_i`` of the BSM description). The hinge ``qpos`` is the relative angle
``theta_i`` and its ``qvel`` the relative rate, so the coordinates map one to one.

Names: body ``"<chain>_seg<i>"``, joint ``"<chain>_hinge<i>"``.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco

from ...spacecraft import Hub
from ...spacecraft.chain import HingedChain
from .spec_parts import _principal, dcm_to_mujoco_quat, frame_values, free_hub_spec, set_body_inertia


def chain_body_name(chain_name: str, i: int) -> str:
    """Name of segment ``i`` of a chain."""
    return f"{chain_name}_seg{i}"


def chain_joint_name(chain_name: str, i: int) -> str:
    """Name of joint ``i`` (parent to segment ``i``) of a chain."""
    return f"{chain_name}_hinge{i}"


def add_chain(parent, chain: HingedChain) -> list:
    """Append the chain's segments below spec body ``parent`` (normally the hub).

    Returns
    -------
    list of mujoco.MjsBody
        The segment bodies, root first.
    """
    bodies = []
    inertia = _principal(chain.inertia_S).tolist()
    for i in range(chain.n_segments):
        if i == 0:
            body = parent.add_body(
                name=chain_body_name(chain.name, 0),
                pos=frame_values(chain.r_HB_B),
                quat=frame_values(dcm_to_mujoco_quat(chain.dcm_HB)),
            )
        else:
            body = bodies[-1].add_body(name=chain_body_name(chain.name, i), pos=[-2.0 * chain.d, 0.0, 0.0])
        body.explicitinertial = True
        body.mass = chain.mass
        body.ipos = [-chain.d, 0.0, 0.0]
        body.inertia = inertia
        body.add_joint(
            name=chain_joint_name(chain.name, i),
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[0.0, 1.0, 0.0],
            stiffness=[chain.k, 0.0, 0.0],
            damping=[chain.c, 0.0, 0.0],
            springref=0.0,
        )
        bodies.append(body)
    return bodies


def hub_chains_spec(hub: Hub, chains: Sequence[HingedChain]) -> mujoco.MjSpec:
    """Free-floating hub (free joint ``"hub_free"``, inertial at ``r_BcB_B`` with the core
    tensor) carrying the given chains, in order; gravity off, contact and constraints off."""
    names = [c.name for c in chains]
    if len(set(names)) != len(names):
        raise ValueError(f"chains must have distinct names, got {names!r}")
    spec, body = free_hub_spec("hub_chains", hub.mass, hub.r_BcB_B.tolist())
    set_body_inertia(body, hub.inertia_Bc_B)
    for chain in chains:
        add_chain(body, chain)
    return spec


def hub_chains_model(hub: Hub, chains: Sequence[HingedChain]) -> mujoco.MjModel:
    """Compiled :func:`hub_chains_spec`. ``qpos = [p (3), quat (4), theta of chain 0 (N_0),
    theta of chain 1, ...]``, ``qvel = [v_world (3), omega_B (3), theta_dot ...]``."""
    return hub_chains_spec(hub, chains).compile()
