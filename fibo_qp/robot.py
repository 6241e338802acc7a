"""A robot model folder: the MuJoCo scene and what the rest of fibo_qp needs to know about the arm.

A model folder (``models/<name>/``) holds ``<name>.xml`` (the robot alone), ``scene.xml`` (the robot, floor, light
and a ``canvas`` mocap body), ``config.yaml`` (defaults that fit the robot, merged under the user's config) and a
``README.md``. From the scene, :class:`Robot` reads:

- the controlled joints: the joints driven by a ``velocity`` actuator, in actuator order;
- their ranges [rad] (``<joint range=...>``) and velocity limits [rad/s] (the actuator's ``ctrlrange``, the
  command interface's limit as in the lab's ``JointGroupVelocityController``);
- their acceleration limits [rad/s²] from ``<custom><numeric name="acceleration_limit" data="..."/></custom>``;
- the pen site ``pen_tip`` and the ``home`` keyframe.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from fibo_qp.data import data_dir
from fibo_qp.errors import ModelError
from fibo_qp.limits import JointLimits

MODELS_DIR = data_dir("models")  # the built-in model folders (in the package, or the checkout's models/)
DEFAULT_ROBOT = "lab_arm"
PEN_SITE = "pen_tip"


def available_robots(models_dir: Path = MODELS_DIR) -> list[str]:
    """Names of the model folders under ``models_dir`` that hold a ``scene.xml``."""
    if not models_dir.is_dir():
        return []
    return sorted(p.name for p in models_dir.iterdir() if (p / "scene.xml").is_file())


@dataclass
class Robot:
    """A velocity-controlled arm with a pen, loaded from a model folder.

    Attributes:
        name: Model folder name.
        folder: Path of the model folder.
        scene_path: Path of the MJCF scene that is simulated.
        model: The compiled MuJoCo model of the scene.
        joint_names: Controlled joints, in actuator order.
        qpos_adr: ``qpos`` address of each controlled joint, shape (n,).
        dof_adr: ``qvel`` address of each controlled joint, shape (n,).
        actuator_ids: The velocity actuator of each joint, shape (n,).
        q_lower: Lower joint limits [rad], shape (n,).
        q_upper: Upper joint limits [rad], shape (n,).
        velocity_limit: Joint velocity limits [rad/s], shape (n,).
        acceleration_limit: Joint acceleration limits [rad/s²], shape (n,).
        pen_site_id: MuJoCo id of the ``pen_tip`` site.
        q_home: Home configuration [rad], shape (n,).
    """

    name: str
    folder: Path
    scene_path: Path
    model: mujoco.MjModel
    joint_names: list[str]
    qpos_adr: np.ndarray
    dof_adr: np.ndarray
    actuator_ids: np.ndarray
    q_lower: np.ndarray
    q_upper: np.ndarray
    velocity_limit: np.ndarray
    acceleration_limit: np.ndarray
    pen_site_id: int
    q_home: np.ndarray

    @property
    def limits(self) -> JointLimits:
        """The joint limits (names, velocity, acceleration, range)."""
        return JointLimits(
            list(self.joint_names), self.velocity_limit, self.acceleration_limit, self.q_lower, self.q_upper
        )

    @property
    def nq(self) -> int:
        """Number of controlled joints."""
        return len(self.joint_names)

    @property
    def config_path(self) -> Path:
        """The folder's default config (may not exist)."""
        return self.folder / "config.yaml"

    @classmethod
    def load(cls, name: str = DEFAULT_ROBOT, models_dir: Path = MODELS_DIR) -> Robot:
        """Load the model folder ``models_dir / name``.

        Raises:
            ModelError: The folder does not exist, or its scene lacks something listed in the module docstring.
        """
        folder = models_dir / name
        scene = folder / "scene.xml"
        if not scene.is_file():
            names = ", ".join(available_robots(models_dir)) or "none"
            raise ModelError(
                f"unknown robot '{name}': no {scene}; available robots: {names} (choose one with --robot NAME)"
            )
        try:
            model = mujoco.MjModel.from_xml_path(str(scene))
        except ValueError as exc:
            raise ModelError(f"{scene}: MuJoCo cannot load it: {exc}") from None
        return cls._from_model(name, folder, scene, model)

    @classmethod
    def _from_model(cls, name: str, folder: Path, scene: Path, model: mujoco.MjModel) -> Robot:
        joint_ids, actuator_ids = [], []
        for a in range(model.nu):
            is_velocity = (
                model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
                and model.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_AFFINE
                and model.actuator_gainprm[a, 0] > 0
                and model.actuator_biasprm[a, 1] == 0
                and model.actuator_biasprm[a, 2] < 0
            )
            if not is_velocity:
                raise ModelError(f"{scene}: actuator {a} is not a velocity actuator on a joint")
            if not model.actuator_ctrllimited[a]:
                raise ModelError(f"{scene}: actuator {a} has no ctrlrange; it sets the joint velocity limit")
            joint_ids.append(int(model.actuator_trnid[a, 0]))
            actuator_ids.append(a)
        if not joint_ids:
            raise ModelError(f"{scene}: no velocity actuators")
        joint_names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in joint_ids]
        if model.njnt != len(joint_ids) or model.nq != len(joint_ids) or model.nv != len(joint_ids):
            raise ModelError(f"{scene}: every joint must be driven by exactly one velocity actuator")
        for j, jname in zip(joint_ids, joint_names, strict=True):
            if int(model.jnt_type[j]) not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
                raise ModelError(f"{scene}: joint '{jname}' must be a hinge or a slide joint")
            if not model.jnt_limited[j]:
                raise ModelError(f"{scene}: joint '{jname}' has no range")
        ctrl = model.actuator_ctrlrange[actuator_ids]
        velocity_limit = np.minimum(-ctrl[:, 0], ctrl[:, 1])
        if np.any(velocity_limit <= 0):
            raise ModelError(f"{scene}: every actuator ctrlrange must contain 0 in its interior")

        acc_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, "acceleration_limit")
        if acc_id < 0:
            raise ModelError(f'{scene}: add <custom><numeric name="acceleration_limit" data="..."/></custom>')
        adr, size = model.numeric_adr[acc_id], model.numeric_size[acc_id]
        acceleration_limit = np.array(model.numeric_data[adr : adr + size], dtype=float)
        if acceleration_limit.shape != (len(joint_ids),) or np.any(acceleration_limit <= 0):
            raise ModelError(
                f"{scene}: numeric 'acceleration_limit' needs {len(joint_ids)} positive values, one per joint"
            )

        pen_site_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, PEN_SITE)
        if pen_site_id < 0:
            raise ModelError(f"{scene}: no site named '{PEN_SITE}'")
        key_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
        if key_id < 0:
            raise ModelError(f"{scene}: no keyframe named 'home'")
        qpos_adr = model.jnt_qposadr[joint_ids].astype(int)
        q_home = np.array(model.key_qpos[key_id, qpos_adr], dtype=float)
        q_lower = model.jnt_range[joint_ids, 0].astype(float)
        q_upper = model.jnt_range[joint_ids, 1].astype(float)
        if np.any(q_home < q_lower) or np.any(q_home > q_upper):
            raise ModelError(f"{scene}: the 'home' keyframe is outside the joint ranges")
        return cls(
            name=name,
            folder=folder,
            scene_path=scene,
            model=model,
            joint_names=joint_names,
            qpos_adr=qpos_adr,
            dof_adr=model.jnt_dofadr[joint_ids].astype(int),
            actuator_ids=np.array(actuator_ids, dtype=int),
            q_lower=q_lower,
            q_upper=q_upper,
            velocity_limit=velocity_limit,
            acceleration_limit=acceleration_limit,
            pen_site_id=int(pen_site_id),
            q_home=q_home,
        )
