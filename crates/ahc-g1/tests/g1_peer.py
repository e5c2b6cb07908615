"""An independent peer for ahc-g1's tests: plays the G1 over Eclipse Cyclone DDS (Python binding).

The unitree_hg IDL types are defined here again from the IDL (not from the Rust code) and the CRC
is Unitree's crc32_core over the C struct layout, computed with Python's struct module.

  g1_peer.py encode           print a reference LowCmd_ / LowState_ as XCDR1 hex + CRC (JSON)
  g1_peer.py robot [options]  publish LowState_ at 500 Hz, take LowCmd_, report JSON on stdout

Run with PYTHONPATH=.deps/py-dds and CYCLONEDDS_URI set by the caller (loopback, unicast peers).
"""

import argparse
import json
import struct
import sys
import time
import zlib
from dataclasses import dataclass, field

import cyclonedds.idl as idl
import cyclonedds.idl.annotations as annotate
import cyclonedds.idl.types as types
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic


@dataclass
@annotate.final
@annotate.autoid("sequential")
class MotorCmd_(idl.IdlStruct, typename="unitree_hg.msg.dds_.MotorCmd_"):
    mode: types.uint8 = 0
    q: types.float32 = 0.0
    dq: types.float32 = 0.0
    tau: types.float32 = 0.0
    kp: types.float32 = 0.0
    kd: types.float32 = 0.0
    reserve: types.uint32 = 0


@dataclass
@annotate.final
@annotate.autoid("sequential")
class LowCmd_(idl.IdlStruct, typename="unitree_hg.msg.dds_.LowCmd_"):
    mode_pr: types.uint8 = 0
    mode_machine: types.uint8 = 0
    motor_cmd: types.array[MotorCmd_, 35] = field(default_factory=lambda: [MotorCmd_() for _ in range(35)])
    reserve: types.array[types.uint32, 4] = field(default_factory=lambda: [0] * 4)
    crc: types.uint32 = 0


@dataclass
@annotate.final
@annotate.autoid("sequential")
class IMUState_(idl.IdlStruct, typename="unitree_hg.msg.dds_.IMUState_"):
    quaternion: types.array[types.float32, 4] = field(default_factory=lambda: [1.0, 0.0, 0.0, 0.0])
    gyroscope: types.array[types.float32, 3] = field(default_factory=lambda: [0.0] * 3)
    accelerometer: types.array[types.float32, 3] = field(default_factory=lambda: [0.0] * 3)
    rpy: types.array[types.float32, 3] = field(default_factory=lambda: [0.0] * 3)
    temperature: types.int16 = 0


@dataclass
@annotate.final
@annotate.autoid("sequential")
class MotorState_(idl.IdlStruct, typename="unitree_hg.msg.dds_.MotorState_"):
    mode: types.uint8 = 0
    q: types.float32 = 0.0
    dq: types.float32 = 0.0
    ddq: types.float32 = 0.0
    tau_est: types.float32 = 0.0
    temperature: types.array[types.int16, 2] = field(default_factory=lambda: [0, 0])
    vol: types.float32 = 0.0
    sensor: types.array[types.uint32, 2] = field(default_factory=lambda: [0, 0])
    motorstate: types.uint32 = 0
    reserve: types.array[types.uint32, 4] = field(default_factory=lambda: [0] * 4)


@dataclass
@annotate.final
@annotate.autoid("sequential")
class LowState_(idl.IdlStruct, typename="unitree_hg.msg.dds_.LowState_"):
    version: types.array[types.uint32, 2] = field(default_factory=lambda: [0, 0])
    mode_pr: types.uint8 = 0
    mode_machine: types.uint8 = 0
    tick: types.uint32 = 0
    imu_state: IMUState_ = field(default_factory=IMUState_)
    motor_state: types.array[MotorState_, 35] = field(default_factory=lambda: [MotorState_() for _ in range(35)])
    wireless_remote: types.array[types.uint8, 40] = field(default_factory=lambda: [0] * 40)
    reserve: types.array[types.uint32, 4] = field(default_factory=lambda: [0] * 4)
    crc: types.uint32 = 0


# The C++ structs in memory, little-endian, natural alignment ('x' = padding).
CMD_FMT = "<2B2x" + "B3x5fI" * 35 + "4I" + "I"
STATE_FMT = "<2I2B2xI" + "13fh2x" + "B3x4f2hf2II4I" * 35 + "40B4I" + "I"
assert struct.calcsize(CMD_FMT) == 1004 and struct.calcsize(STATE_FMT) == 2092


def crc32_core(words):
    crc = 0xFFFFFFFF
    for word in words:
        bit = 1 << 31
        for _ in range(32):
            if crc & 0x80000000:
                crc = ((crc << 1) & 0xFFFFFFFF) ^ 0x04C11DB7
            else:
                crc = (crc << 1) & 0xFFFFFFFF
            if word & bit:
                crc ^= 0x04C11DB7
            bit >>= 1
    return crc


# Bit-reversal of every byte value, for the fast path below.
REVERSED = bytes(int(f"{b:08b}"[::-1], 2) for b in range(256))


def crc32_fast(words):
    """crc32_core at C speed: MSB-first CRC over big-endian words = zlib's reflected CRC-32 over
    bit-reversed bytes, its result reflected back and its final XOR undone."""
    data = struct.pack(">%dI" % len(words), *words).translate(REVERSED)
    r = zlib.crc32(data) ^ 0xFFFFFFFF
    return int(f"{r:032b}"[::-1], 2)


SLOW = False


def crc_of(fmt, values):
    raw = struct.pack(fmt, *values)
    words = struct.unpack("<%dI" % (len(raw) // 4 - 1), raw[:-4])
    fast = crc32_fast(words)
    if SLOW:
        assert crc32_core(words) == fast, "fast CRC path disagrees with crc32_core"
    return fast


def cmd_crc(c):
    v = [c.mode_pr, c.mode_machine]
    for m in c.motor_cmd:
        v += [m.mode, m.q, m.dq, m.tau, m.kp, m.kd, m.reserve]
    return crc_of(CMD_FMT, v + list(c.reserve) + [c.crc])


def state_crc(s):
    i = s.imu_state
    v = list(s.version) + [s.mode_pr, s.mode_machine, s.tick]
    v += list(i.quaternion) + list(i.gyroscope) + list(i.accelerometer) + list(i.rpy) + [i.temperature]
    for m in s.motor_state:
        v += [m.mode, m.q, m.dq, m.ddq, m.tau_est] + list(m.temperature) + [m.vol]
        v += list(m.sensor) + [m.motorstate] + list(m.reserve)
    return crc_of(STATE_FMT, v + list(s.wireless_remote) + list(s.reserve) + [s.crc])


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def reference_cmd():
    c = LowCmd_(mode_pr=1, mode_machine=5)
    for i, m in enumerate(c.motor_cmd):
        m.mode = i % 2
        m.q, m.dq, m.tau = f32(0.01 * i), f32(-0.5 * i), f32(0.25 * i)
        m.kp, m.kd, m.reserve = f32(10.0 + i), f32(1.0 + 0.125 * i), 1000 + i
    c.reserve = [1, 2, 3, 4]
    c.crc = cmd_crc(c)
    return c


def reference_state():
    s = LowState_(version=[7, 8], mode_pr=0, mode_machine=5, tick=123456)
    s.imu_state.quaternion = [f32(0.9), f32(0.1), f32(-0.2), f32(0.3)]
    s.imu_state.gyroscope = [f32(0.5), f32(-0.25), f32(0.125)]
    s.imu_state.accelerometer = [0.0, 0.0, f32(9.81)]
    s.imu_state.temperature = -3
    for i, m in enumerate(s.motor_state):
        m.mode = 1
        m.q, m.dq, m.ddq, m.tau_est = f32(0.02 * i), f32(0.1 * i), f32(-i), f32(0.5 * i)
        m.temperature = [30 + i, -i]
        m.vol = f32(48.5)
        m.sensor = [i, 2 * i]
        m.motorstate = 0x100 + i
        m.reserve = [i, i + 1, i + 2, i + 3]
    s.wireless_remote = [(3 * k) % 256 for k in range(40)]
    s.reserve = [9, 10, 11, 12]
    s.crc = state_crc(s)
    return s


def encode():
    global SLOW
    SLOW = True  # check the fast path against the bitwise core on the reference messages
    c, s = reference_cmd(), reference_state()
    print(json.dumps({
        "lowcmd_hex": c.serialize().hex(), "lowcmd_crc": c.crc,
        "lowstate_hex": s.serialize().hex(), "lowstate_crc": s.crc,
    }))


def robot_state(pose):
    s = LowState_(mode_pr=0, mode_machine=5)
    for i in range(29):
        s.motor_state[i].mode = 1
        s.motor_state[i].q = pose[i]
    return s


# LowCmd_ in XCDR1 (after the 4-byte header): motor 0's mode follows the two octets at offset 2,
# so only one padding byte precedes its q; later motors are 28 bytes each (mode + 3 padding).
CMD_CDR_FMT = "<4x2BBx5fI" + "B3x5fI" * 34 + "4I" + "I"
assert struct.calcsize(CMD_CDR_FMT) == 1004


def parse_cmd(raw):
    """LowCmd_ from its serialized bytes with struct (fast), as a LowCmd_ object."""
    v = struct.unpack(CMD_CDR_FMT, raw[:1004])
    c = LowCmd_(mode_pr=v[0], mode_machine=v[1], reserve=list(v[247:251]), crc=v[251])
    for i in range(35):
        m = v[2 + 7 * i: 9 + 7 * i]
        c.motor_cmd[i] = MotorCmd_(mode=m[0], q=m[1], dq=m[2], tau=m[3], kp=m[4], kd=m[5], reserve=m[6])
    return c


STATE_TICK_AT = 4 + 12  # header + version[2] + 2 octets + 2 padding


def robot(a):
    from cyclonedds._clayer import ddspy_take, ddspy_write
    from cyclonedds.core import InstanceState, SampleState, ViewState

    dp = DomainParticipant(a.domain)
    w = DataWriter(dp, Topic(dp, a.state_topic, LowState_))
    r = DataReader(dp, Topic(dp, a.cmd_topic, LowCmd_))
    mask = SampleState.Any | ViewState.Any | InstanceState.Any
    pose = [f32(0.05 * ((i % 5) - 2)) for i in range(29)]
    s = robot_state(pose)
    # Cyclone's own serializer makes the template; each state patches tick and crc into it.
    template = bytearray(s.serialize())
    assert len(template) == 4 + 2088, len(template)
    period = 1.0 / a.hz
    t0 = time.perf_counter()
    next_t, tick, sent, last_pub = t0, 0, {}, None
    rep = {"published": 0, "corrupted_ticks": [], "received": 0, "crc_bad": 0, "mode_machine": [],
           "mode_pr": [], "motor_mode_ok": True, "first": None, "typed_checks": 0, "typed_mismatch": 0,
           "after_stop": 0, "after_stop_damped": 0, "first_damped_after_stop_ms": None,
           "kd_after_stop": [], "latency_ms": []}
    while True:
        now = time.perf_counter()
        if now - t0 > a.seconds:
            break
        publishing = now - t0 < a.stop_state_at
        if publishing and now >= next_t:
            tick += 2
            s.tick, s.crc = tick, 0
            crc = state_crc(s)
            if tick in a.corrupt_ticks:
                crc ^= 0x00FF00FF
                rep["corrupted_ticks"].append(tick)
            struct.pack_into("<I", template, STATE_TICK_AT, tick)
            struct.pack_into("<I", template, len(template) - 4, crc)
            ddspy_write(w._ref, bytes(template))
            sent[tick] = time.perf_counter()
            last_pub = sent[tick]
            rep["published"] += 1
            next_t += period
            if next_t < now:
                next_t = now + period
        # A few commands per pass: parsing in Python is slow, and a long batch would delay the
        # next state past the runtime's 20 ms watchdog (the robot must publish on time).
        taken = ddspy_take(r._ref, mask, 4)
        for raw, info in taken if not isinstance(taken, int) else []:
            if not info.valid_data:
                continue
            t = time.perf_counter()
            c = parse_cmd(raw)
            rep["received"] += 1
            if rep["received"] % 50 == 1:  # Cyclone's typed deserializer must agree
                rep["typed_checks"] += 1
                if LowCmd_.deserialize(raw) != c:
                    rep["typed_mismatch"] += 1
            if cmd_crc(c) != c.crc:
                rep["crc_bad"] += 1
            for key in ("mode_machine", "mode_pr"):
                if getattr(c, key) not in rep[key]:
                    rep[key].append(getattr(c, key))
            if any(m.mode != 1 for m in c.motor_cmd[:29]) or any(m.mode != 0 for m in c.motor_cmd[29:]):
                rep["motor_mode_ok"] = False
            if rep["first"] is None:
                rep["first"] = {k: [getattr(m, k) for m in c.motor_cmd[:29]] for k in ("q", "dq", "tau", "kp", "kd")}
            if c.reserve[0] in sent:
                rep["latency_ms"].append((t - sent.pop(c.reserve[0])) * 1e3)
            if not publishing and last_pub is not None:
                rep["after_stop"] += 1
                if all(m.kp == 0.0 for m in c.motor_cmd[:29]):
                    rep["after_stop_damped"] += 1
                    if rep["first_damped_after_stop_ms"] is None:
                        rep["first_damped_after_stop_ms"] = (t - last_pub) * 1e3
                    if c.motor_cmd[0].kd not in rep["kd_after_stop"]:
                        rep["kd_after_stop"].append(c.motor_cmd[0].kd)
        wait = next_t - time.perf_counter() if publishing else 0.001
        time.sleep(min(max(wait, 0.0), 0.0005))
    print(json.dumps(rep), flush=True)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("what", choices=["encode", "robot"])
    p.add_argument("--domain", type=int, default=0)
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument("--stop-state-at", type=float, default=1e9)
    p.add_argument("--hz", type=float, default=500.0)
    p.add_argument("--corrupt-ticks", type=lambda s: {int(x) for x in s.split(",") if x}, default=set())
    p.add_argument("--cmd-topic", default="rt/lowcmd")
    p.add_argument("--state-topic", default="rt/lowstate")
    a = p.parse_args()
    encode() if a.what == "encode" else robot(a)


if __name__ == "__main__":
    sys.exit(main())
