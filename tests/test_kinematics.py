from __future__ import annotations

import mujoco
import numpy as np
import pytest

from cart.sim.control.kinematics import forward_kinematics, inverse_kinematics, jacobian_transpose_times


@pytest.mark.parametrize("robot", ["anymal", "go2", "spot"])
def test_leg_kinematics_match_mujoco(sim_factory, robot):
    sim = sim_factory(f"robot={robot}", "terrain=flat")
    m, d, lay = sim.model, sim.data, sim.layout
    kin = lay.kinematics
    rng = np.random.default_rng(0)
    q = rng.uniform(-0.6, 0.6, (4, 3))
    q[:, 2] = (np.abs(q[:, 2]) + 0.3) * kin.knee_sign
    d.qpos[lay.joint_qpos] = q.ravel()
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    rot, origin = d.xmat[lay.trunk_body].reshape(3, 3), d.xpos[lay.trunk_body]
    feet = (d.geom_xpos[lay.foot_geoms] - origin) @ rot
    np.testing.assert_allclose(forward_kinematics(kin, q), feet, atol=1e-9)
    np.testing.assert_allclose(forward_kinematics(kin, inverse_kinematics(kin, feet)), feet, atol=1e-9)
    force = rng.normal(size=(4, 3))
    jac = np.zeros((3, m.nv))
    tau = jacobian_transpose_times(kin, q, force)
    for leg in range(4):
        mujoco.mj_jacGeom(m, d, jac, None, lay.foot_geoms[leg])
        local = rot.T @ jac[:, lay.joint_dof[3 * leg:3 * leg + 3]]
        np.testing.assert_allclose(local.T @ force[leg], tau[leg], atol=1e-9)
