"""Running a joint trajectory on a robot's MuJoCo model, as its own controller would.

The controller model (``robots.controllers``) turns the trajectory into servo set-points at
the controller's rate; each joint's position actuator is a PD servo, kp (q_ref - q) +
kv (qd_ref - qd), written as a single MuJoCo position actuator whose set-point carries the
velocity feed-forward (q_ref + kv/kp qd_ref), plus the controller's torque feed-forward where
it sends one; on a series-elastic joint both act on the motor, which drives the link through
the spring (``robots.mujoco_model``). Gravity is compensated at the links, inside their effort
limits. Because the references do not depend on the measured state, the
physics of one or many repetitions runs in a single ``mujoco.rollout`` call, in C, with
several repetitions spread over MuJoCo's roll-out threads (``PHYSICS_THREADS``).

Repetitions: a ``Perturbation`` makes seeded, bounded changes (servo gains, joint friction and
damping, a start offset, hand-position sensor noise), with bounds from the robot's spec, so
repeated executions spread the way a real robot's do.
"""

from __future__ import annotations

import copy
import os
import threading
import time as clock
from dataclasses import dataclass, field
from typing import Protocol

import mujoco
import mujoco.rollout
import numpy as np

from gesto import cancellation
from gesto.robots.arrays import frozen
from gesto.robots.controllers import controller_references
from gesto.robots.errors import InvalidConfiguration, RobotError
from gesto.robots.robot import Robot

SETTLE_TIME = 0.5  # [s] recorded after the trajectory ends: a lagging arm is still arriving
DEFAULT_BOUNDS = {
    "gain": 0.10,  # servo kp and kv scaled by a factor in [1 - b, 1 + b]
    "friction": 0.30,  # joint friction and damping scaled by [1 - b, 1 + b]
    "start_offset": 0.002,  # [rad], uniform in [-b, b] per joint
    "sensor_noise": 0.0005,  # [m], standard deviation of the hand position measurement
}


class Trajectory(Protocol):
    joint_names: tuple[str, ...]
    time: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray


@dataclass(frozen=True)
class Perturbation:
    """Changes to the nominal robot for one repetition; ``Perturbation.none(n)`` is nominal."""

    gain_scale: np.ndarray  # per joint, multiplies kp and kv, shape (n,)
    friction_scale: np.ndarray  # per joint, multiplies friction and damping, shape (n,)
    start_offset: np.ndarray  # [rad], added to the first configuration, shape (n,)
    sensor_noise: float  # [m], std of the noise on the recorded hand position
    seed: int | None

    @classmethod
    def none(cls, dof: int) -> Perturbation:
        return cls(np.ones(dof), np.ones(dof), np.zeros(dof), 0.0, None)

    @classmethod
    def draw(cls, robot: Robot, seed: int) -> Perturbation:
        """A random perturbation within the spec's bounds (``simulation.perturbation``)."""
        bounds = {**DEFAULT_BOUNDS, **robot.spec.perturbation}
        rng = np.random.default_rng(seed)
        n = robot.dof
        return cls(
            gain_scale=1.0 + rng.uniform(-bounds["gain"], bounds["gain"], n),
            friction_scale=1.0 + rng.uniform(-bounds["friction"], bounds["friction"], n),
            start_offset=rng.uniform(-bounds["start_offset"], bounds["start_offset"], n),
            sensor_noise=float(bounds["sensor_noise"]),
            seed=int(seed),
        )


@dataclass(frozen=True)
class Execution:
    """What the simulated robot did, recorded at every control tick of the trajectory.

    Arrays have k rows for the ticks ``time`` [s], which run ``SETTLE_TIME`` past the
    trajectory's end. ``hand_positions`` [m] include the sensor noise of the perturbation.
    """

    time: np.ndarray  # (k,)
    hand_positions: np.ndarray  # (k, 3)
    joint_positions: np.ndarray  # [rad], (k, n)
    joint_velocities: np.ndarray  # [rad/s], (k, n): the links' (past the spring if elastic)
    joint_torques: np.ndarray  # total actuator torque at each joint [N m], (k, n)
    perturbation: Perturbation
    wall_time: float  # [s] spent simulating (shared evenly in a batch)

    @property
    def real_time_factor(self) -> float:
        return float(self.time[-1] / self.wall_time) if self.wall_time > 0 else float("inf")


def simulate(robot: Robot, trajectory: Trajectory, seed: int | None = None,
             perturbation: Perturbation | bool | None = None) -> Execution:
    """Run ``trajectory`` on ``robot`` from rest at its first configuration.

    ``perturbation``: None or False for the nominal robot, True to draw one from ``seed``
    (``seed`` is then required), or a ``Perturbation``.
    """
    if perturbation is True:
        if seed is None:
            raise RobotError("a drawn perturbation needs a seed, got seed=None")
        perturbation = Perturbation.draw(robot, seed)
    elif perturbation is None or perturbation is False:
        perturbation = Perturbation.none(robot.dof)
    return simulate_batch(robot, trajectory, [perturbation])[0]


def simulate_repetitions(robot: Robot, trajectory: Trajectory, repetitions: int,
                         seed: int) -> list[Execution]:
    """``repetitions`` perturbed executions, repetition i drawn from seed ``seed + i``."""
    if not isinstance(repetitions, int) or repetitions < 1:
        raise RobotError(f"repetitions must be a positive integer, got {repetitions!r}")
    draws = [Perturbation.draw(robot, seed + i) for i in range(repetitions)]
    return simulate_batch(robot, trajectory, draws)


def simulate_batch(robot: Robot, trajectory: Trajectory,
                   perturbations: list[Perturbation]) -> list[Execution]:
    """One execution per perturbation, rolled out together."""
    _check(robot, trajectory)
    nominal = robot.mujoco_model()
    timestep = nominal.opt.timestep
    record_period = float(trajectory.time[1] - trajectory.time[0])
    duration = float(trajectory.time[-1]) + SETTLE_TIME
    references = controller_references(
        robot, np.asarray(trajectory.time), np.asarray(trajectory.positions),
        np.asarray(trajectory.velocities), getattr(trajectory, "accelerations", None), duration)
    steps_per_tick = max(round(references.period / timestep), 1)
    kp = np.array([j.kp for j in robot.spec.joints])
    kv = np.array([j.kv for j in robot.spec.joints])
    # The controller's feed-forward uses the nominal gains; a perturbed servo then tracks it
    # slightly off, as a real one whose gains drift does.
    controls = references.positions + (kv / kp) * references.velocities
    elastic = [i for i, j in enumerate(robot.spec.joints) if j.spring is not None]
    if elastic:
        controls = np.hstack([controls, references.efforts])
    setpoints = np.repeat(controls, steps_per_tick, axis=0)
    nstep = int(np.ceil(duration / timestep - 1e-9))
    setpoints = setpoints[:nstep]
    if setpoints.shape[0] < nstep:
        setpoints = np.vstack([setpoints, np.repeat(setpoints[-1:], nstep - len(setpoints), 0)])

    workspace = _workspace(nominal)
    data = workspace.data
    models, states, first_sensors = [], [], []
    for b, p in enumerate(perturbations):
        model = _perturbed(nominal, p, workspace.model(b))
        mujoco.mj_resetData(model, data)  # as a fresh MjData starts
        start = np.clip(np.asarray(trajectory.positions[0]) + p.start_offset,
                        robot.limits.position_lower, robot.limits.position_upper)
        data.qpos[:robot.dof] = start
        data.qpos[robot.dof:] = start[elastic]  # each spring starts relaxed
        data.qvel[:] = 0.0
        data.ctrl[:] = setpoints[0]
        mujoco.mj_forward(model, data)
        first_sensors.append(data.sensordata.copy())
        state = np.empty(mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS))
        mujoco.mj_getState(model, data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        models.append(model)
        states.append(state)

    started = clock.perf_counter()
    state_out, sensors = _rollout(models, workspace, np.array(states), setpoints)
    wall = (clock.perf_counter() - started) / len(models)

    n = robot.dof
    nq = nominal.nq
    qpos_slice = slice(1, 1 + n)  # full-physics state: time, qpos, qvel, act
    qvel_slice = slice(1 + nq, 1 + nq + n)
    record_times = np.arange(int(np.floor(duration / record_period + 1e-9)) + 1) * record_period
    step_index = np.clip(np.rint(record_times / timestep).astype(int) - 1, -1, nstep - 1)
    executions = []
    for b, p in enumerate(perturbations):
        all_sensors = np.vstack([first_sensors[b][None], sensors[b]])
        all_q = np.vstack([states[b][None, qpos_slice], state_out[b][:, qpos_slice]])
        all_qd = np.vstack([states[b][None, qvel_slice], state_out[b][:, qvel_slice]])
        rows = step_index + 1
        hands = all_sensors[rows, :3].copy()
        if p.sensor_noise > 0:
            rng = np.random.default_rng(None if p.seed is None else p.seed + 7919)
            hands += rng.normal(0.0, p.sensor_noise, hands.shape)
        executions.append(Execution(
            time=frozen(record_times),
            hand_positions=frozen(hands),
            joint_positions=frozen(all_q[rows]),
            joint_velocities=frozen(all_qd[rows]),
            joint_torques=frozen(_joint_torques(all_sensors[rows], n, elastic)),
            perturbation=p,
            wall_time=wall,
        ))
    return executions


def _joint_torques(sensors: np.ndarray, n: int, elastic: list[int]) -> np.ndarray:
    """Each joint's total actuator torque: at the link, plus at its motor if elastic."""
    torques = sensors[:, 3:3 + n].copy()
    torques[:, elastic] += sensors[:, 3 + n:3 + n + len(elastic)]
    return torques


# Each repetition is rolled out whole, in one ``mujoco.rollout`` call: a call restarts
# MuJoCo's constraint solver from a zero warm start (rollout.cc, when no ``initial_warmstart``
# is given, and the qacc to give is not among its outputs), so cutting a roll-out in time
# would change the physics at every cut (by up to 7e-7 on the Panda's 1 ms steps). The
# cancellation points are between groups of repetitions: the longest trajectory (10 s, at
# 1 ms a step, the Panda) rolls out in 0.1 s here, the others in under 0.05 s.
# Repetitions of one batch simulated at once, each on its own MjData in MuJoCo's roll-out
# thread pool: the cores this process may run on. Every repetition starts from its own full
# state, whatever its MjData ran before, so the states are the same to the bit as one after
# the other (a test checks); ``bench/physics_threads.py``: 10 repetitions in 0.63x the time
# on this 2-core machine, 2 in 0.67-0.74x. One repetition, the default, runs on the calling
# thread.
PHYSICS_THREADS = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (
    os.cpu_count() or 1)


def set_physics_threads(count: int) -> None:
    """Simulate at most ``count`` repetitions of one batch at once (``PHYSICS_THREADS``). The
    service sets 1 (``GESTO_PHYSICS_THREADS``): its computations already run in parallel, and
    under load the roll-out threads cost it 5-18% of its throughput
    (``bench/physics_threads.py --load``)."""
    global PHYSICS_THREADS
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise RobotError(f"physics threads: a positive integer, got {count!r}")
    PHYSICS_THREADS = count


def _rollout(models, workspace: _Workspace, states: np.ndarray, setpoints: np.ndarray):
    """``mujoco.rollout`` of every model over all of ``setpoints``, as many repetitions at a
    time as there are threads, with a ``cancellation.check()`` before each group, on the
    workspace's scratch data (reset first, so each starts as a fresh one) and its thread
    pool. Each repetition's result depends on its model and state alone, not on the group it
    ran in (a test checks)."""
    threads = max(1, min(len(models), PHYSICS_THREADS))
    data, runner = workspace.threads(threads)
    for scratch in data:
        mujoco.mj_resetData(models[0], scratch)
    outputs, sensor_parts = [], []
    for start in range(0, len(models), threads):
        cancellation.check()
        group = models[start:start + threads]
        state_out, sensors = runner.rollout(
            group, data, states[start:start + threads],
            np.broadcast_to(setpoints, (len(group), *setpoints.shape)).copy())
        outputs.append(state_out)
        sensor_parts.append(sensors)
    return np.concatenate(outputs, axis=0), np.concatenate(sensor_parts, axis=0)


def _check(robot: Robot, trajectory: Trajectory) -> None:
    if tuple(trajectory.joint_names) != tuple(robot.joint_names):
        raise InvalidConfiguration(
            f"the trajectory's joints {list(trajectory.joint_names)} are not {robot.name}'s "
            f"{list(robot.joint_names)}"
        )
    time = np.asarray(trajectory.time)
    if time.ndim != 1 or time.size < 2 or not np.all(np.diff(time) > 0):
        raise InvalidConfiguration("a trajectory needs at least two increasing time stamps")
    robot.check_configuration(trajectory.positions[0])


@dataclass
class _Workspace:
    """What simulating on one model allocates, kept per thread and reused: an MjData (making
    one costs about 2 ms here, as much as a hundred physics steps of a 7-joint arm), the
    copies of the model that perturbations write into (1 ms each), and for batches the
    roll-out's thread pool with an MjData per thread."""

    nominal: mujoco.MjModel
    data: mujoco.MjData
    copies: list
    extra_data: list = field(default_factory=list)
    runners: dict = field(default_factory=dict)

    def model(self, index: int) -> mujoco.MjModel:
        while len(self.copies) <= index:
            self.copies.append(copy.copy(self.nominal))
        return self.copies[index]

    def threads(self, count: int) -> tuple[list, mujoco.rollout.Rollout]:
        """``count`` scratch MjData (the first is ``data``) and a roll-out runner with a pool
        of ``count`` threads (none for one: it runs on the calling thread)."""
        while len(self.extra_data) < count - 1:
            self.extra_data.append(mujoco.MjData(self.nominal))
        runner = self.runners.get(count)
        if runner is None:
            runner = self.runners[count] = mujoco.rollout.Rollout(
                nthread=0 if count == 1 else count)
        return [self.data, *self.extra_data[:count - 1]], runner


_WORKSPACES = threading.local()
MAX_KEPT_COPIES = 16  # a batch of more repetitions makes its extra copies and drops them


def _workspace(nominal: mujoco.MjModel) -> _Workspace:
    """This thread's workspace for ``nominal`` (held with it, so its id is not reused)."""
    kept = getattr(_WORKSPACES, "by_model", None)
    if kept is None:
        kept = _WORKSPACES.by_model = {}
    workspace = kept.get(id(nominal))
    if workspace is None or workspace.nominal is not nominal:
        workspace = kept[id(nominal)] = _Workspace(nominal, mujoco.MjData(nominal), [])
    del workspace.copies[MAX_KEPT_COPIES:]
    return workspace


def _perturbed(nominal: mujoco.MjModel, p: Perturbation, model: mujoco.MjModel
               ) -> mujoco.MjModel:
    """``model`` (a copy of ``nominal``) with the perturbation's gains, friction and damping:
    every value a perturbation changes is written, from the nominal one, so a reused copy
    ends as a fresh one would."""
    n = p.gain_scale.size  # the servos come first; feed-forward motors after them
    kp = nominal.actuator_gainprm[:n, 0] * p.gain_scale
    kv = -nominal.actuator_biasprm[:n, 2] * p.gain_scale
    model.actuator_gainprm[:n, 0] = kp
    model.actuator_biasprm[:n, 1] = -kp
    model.actuator_biasprm[:n, 2] = -kv
    # Link dofs first, then the motors of the elastic joints, which carry their friction.
    scale = np.concatenate([p.friction_scale, p.friction_scale[_elastic_index(nominal, n)]])
    model.dof_frictionloss[:] = nominal.dof_frictionloss * scale
    model.dof_damping[:] = nominal.dof_damping * scale
    return model


def _elastic_index(model: mujoco.MjModel, n: int) -> np.ndarray:
    """Which spec joints the motor dofs ``n..nv`` belong to (their servo's joint)."""
    motors = np.arange(n, model.nv)
    servo_dof = model.jnt_dofadr[model.actuator_trnid[:n, 0]]
    return np.array([int(np.flatnonzero(servo_dof == m)[0]) for m in motors], dtype=int)
