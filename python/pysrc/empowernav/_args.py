"""Argument checks shared by the environments (the Rust side checks the rest as the TOML config)."""

import numpy as np


def check_bool(name, value):
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} = {value!r} is out of range: allowed True or False")
    return bool(value)


def check_int(name, value, lo, hi):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} = {value!r} is out of range: allowed an integer in {lo}..={hi}")
    if not lo <= int(value) <= hi:
        raise ValueError(f"{name} = {value} is out of range: allowed an integer in {lo}..={hi}")
    return int(value)


def check_options(options):
    """`reset`'s options: case (an integer) and phase ("test", "val" or "train")."""
    options = {} if options is None else options
    if not isinstance(options, dict):
        raise ValueError(f"options = {options!r} is out of range: allowed a dict with case and phase")
    unknown = set(options) - {"case", "phase"}
    if unknown:
        raise ValueError(f"options: unknown keys {sorted(unknown)}: allowed case, phase")
    phase = options.get("phase", "test")
    if phase not in ("test", "val", "train"):
        raise ValueError(f"phase = {phase!r} is out of range: allowed \"test\", \"val\" or \"train\"")
    case = options.get("case")
    if case is not None:
        # CrowdNav's test and validation sets hold 1000 cases; training seeds are 2000 + case.
        case = check_int("case", case, 0, 999 if phase != "train" else 2**32 - 2001)
    return case, phase


def actions_of(action, n):
    """`n` actions as float32 bytes, or a ValueError naming the shape or value that is wrong."""
    try:
        a = np.asarray(action, dtype=np.float32)
    except (TypeError, ValueError) as e:
        raise ValueError(f"action = {action!r} is out of range: allowed {n} x 2 numbers ({e})") from None
    shape = (2,) if n == 1 else (n, 2)
    if a.shape != shape and not (n == 1 and a.shape == (1, 2)):
        raise ValueError(f"action has shape {a.shape}: allowed {shape} (vx, vy in units of v_pref)")
    # Finiteness is checked by `Worlds.step`, before any world steps.
    return np.ascontiguousarray(a, dtype="<f4").tobytes()




def check_obs_type(obs_type):
    if obs_type not in ("sac", "sac-walls", "joint"):
        raise ValueError(f"obs_type = {obs_type!r} is out of range: allowed \"sac\" (the SAC vector, the ONNX "
                         "contract), \"sac-walls\" (the same with 16 rays to the walls, contract 2) or \"joint\" "
                         "(CrowdNav's joint state)")
    return obs_type
