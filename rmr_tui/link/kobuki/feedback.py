"""Feedback datagrams (robot -> console): ``LEN | sub-payloads | CS``, decoded strictly."""

from __future__ import annotations

import math
import struct
from collections.abc import Callable
from typing import Any, NamedTuple

from rmr_tui.link.errors import CodecError
from rmr_tui.link.kobuki.sensors import (
    BasicSensors,
    CliffADC,
    ControllerInfo,
    DockingIR,
    Feedback,
    FirmwareVersion,
    GeneralPurposeInput,
    HardwareVersion,
    Inertial,
    MotorCurrent,
    RawGyro,
    UniqueDeviceId,
)
from rmr_tui.link.kobuki.wire import (
    GAIN_SCALE,
    frame,
    pack,
    split_subpayloads,
    sub,
    wire_int,
    xor,
)

__all__ = ["decode_feedback", "encode_feedback", "SYNC_STAMP_SIZE"]

# ---- feedback wire layout (docs/protocol.md) ----
ID_BASIC = 0x01
ID_DOCKING_IR = 0x03
ID_INERTIAL = 0x04
ID_CLIFF_ADC = 0x05
ID_MOTOR_CURRENT = 0x06
ID_HARDWARE_VERSION = 0x0A
ID_FIRMWARE_VERSION = 0x0B
ID_RAW_GYRO = 0x0D
ID_GPIO = 0x10
ID_UNIQUE_ID = 0x13
ID_CONTROLLER_INFO = 0x15

BASIC_FMT = struct.Struct("<HBBBHHbbBBBB")  # 15 bytes
DOCKING_IR_FMT = struct.Struct("<BBB")  # 3
INERTIAL_FMT = struct.Struct("<hh3x")  # 7: heading, rate, 3 unused
CLIFF_ADC_FMT = struct.Struct("<HHH")  # 6
MOTOR_CURRENT_FMT = struct.Struct("<BB")  # 2
VERSION_FMT = struct.Struct("<BBBx")  # 4: patch, minor, major, 0
RAW_GYRO_HEAD_FMT = struct.Struct("<BB")  # frame id, word count
RAW_GYRO_SAMPLE_SIZE = 6  # x, y, z i16
RAW_GYRO_AXES = 3
GPIO_FMT = struct.Struct("<H4H6x")  # 16: digital, 4 analog, 3 unused u16
UNIQUE_ID_FMT = struct.Struct("<3I")  # 12
CONTROLLER_FMT = struct.Struct("<B3I")  # 13: type, P, I, D (x 1000)

SYNC_STAMP_SIZE = 4  # an optional u32 after a feedback datagram's checksum (librobot_RMR reads one)

# ---- wire units ----
BATTERY_PER_V = 10.0  # wire unit 0.1 V
CENTIDEG_PER_DEG = 100.0  # heading 0.01 deg, heading rate 0.01 deg/s
CURRENT_PER_A = 100.0  # wire unit 10 mA
GYRO_DEG_S_PER_DIGIT = 0.00875


# -- per-sub-payload decoders (body has already been size-checked) --


def _dec_basic(body: bytes) -> BasicSensors:
    (ts, bumper, drop, cliff, enc_l, enc_r, pwm_l, pwm_r, buttons, charger, battery,
     overcurrent) = BASIC_FMT.unpack(body)
    return BasicSensors(ts, bumper, drop, cliff, enc_l, enc_r, pwm_l, pwm_r, buttons, charger,
                        battery / BATTERY_PER_V, overcurrent)


def _enc_basic(b: BasicSensors) -> bytes:
    return pack(BASIC_FMT, b.timestamp_ms, b.bumper, b.wheel_drop, b.cliff, b.encoder_left,
                 b.encoder_right, b.pwm_left, b.pwm_right, b.buttons, b.charger,
                 wire_int(b.battery_v, BATTERY_PER_V), b.overcurrent)


def _dec_inertial(body: bytes) -> Inertial:
    heading, rate = INERTIAL_FMT.unpack(body)
    return Inertial(math.radians(heading / CENTIDEG_PER_DEG), math.radians(rate / CENTIDEG_PER_DEG))


def _enc_inertial(x: Inertial) -> bytes:
    return pack(INERTIAL_FMT, wire_int(math.degrees(x.heading_rad), CENTIDEG_PER_DEG),
                 wire_int(math.degrees(x.heading_rate_rad_s), CENTIDEG_PER_DEG))


def _dec_motor_current(body: bytes) -> MotorCurrent:
    left, right = MOTOR_CURRENT_FMT.unpack(body)
    return MotorCurrent(left / CURRENT_PER_A, right / CURRENT_PER_A)


def _enc_motor_current(x: MotorCurrent) -> bytes:
    return pack(MOTOR_CURRENT_FMT, wire_int(x.left_a, CURRENT_PER_A),
                 wire_int(x.right_a, CURRENT_PER_A))


def _dec_version(cls: type) -> Callable[[bytes], Any]:
    def dec(body: bytes) -> Any:
        patch, minor, major = VERSION_FMT.unpack(body)
        return cls(major, minor, patch)
    return dec


def _enc_version(x: HardwareVersion | FirmwareVersion) -> bytes:
    return pack(VERSION_FMT, x.patch, x.minor, x.major)


def _gyro_ok(size: int) -> bool:
    body = size - RAW_GYRO_HEAD_FMT.size
    return body >= 0 and body % RAW_GYRO_SAMPLE_SIZE == 0


def _dec_raw_gyro(body: bytes) -> RawGyro:
    frame_id, words = RAW_GYRO_HEAD_FMT.unpack_from(body)
    n = (len(body) - RAW_GYRO_HEAD_FMT.size) // RAW_GYRO_SAMPLE_SIZE
    if words != RAW_GYRO_AXES * n:
        raise CodecError(f"raw gyro word count {words} does not match size {len(body)}")
    raw = struct.unpack_from(f"<{words}h", body, RAW_GYRO_HEAD_FMT.size)
    rad = [math.radians(r * GYRO_DEG_S_PER_DIGIT) for r in raw]
    samples = tuple((rad[k], rad[k + 1], rad[k + 2]) for k in range(0, words, RAW_GYRO_AXES))
    return RawGyro(frame_id, samples)


def _enc_raw_gyro(g: RawGyro) -> bytes:
    if any(len(s) != RAW_GYRO_AXES for s in g.samples):
        raise CodecError("raw gyro samples must be (x, y, z)")
    words = [wire_int(math.degrees(a) / GYRO_DEG_S_PER_DIGIT) for s in g.samples for a in s]
    if len(words) > 0xFF:
        raise CodecError("too many raw gyro samples")
    head = pack(RAW_GYRO_HEAD_FMT, g.frame_id, len(words))
    return head + pack(struct.Struct(f"<{len(words)}h"), *words)


def _dec_gpio(body: bytes) -> GeneralPurposeInput:
    digital, *analog = GPIO_FMT.unpack(body)
    return GeneralPurposeInput(digital, (analog[0], analog[1], analog[2], analog[3]))


def _dec_controller(body: bytes) -> ControllerInfo:
    kind, p, i, d = CONTROLLER_FMT.unpack(body)
    return ControllerInfo(kind, p / GAIN_SCALE, i / GAIN_SCALE, d / GAIN_SCALE)


def _enc_controller(c: ControllerInfo) -> bytes:
    return pack(CONTROLLER_FMT, c.type, wire_int(c.p, GAIN_SCALE), wire_int(c.i, GAIN_SCALE),
                 wire_int(c.d, GAIN_SCALE))


class _SubCodec(NamedTuple):
    field: str  # the Feedback attribute
    size_ok: Callable[[int], bool]
    decode: Callable[[bytes], Any]
    encode: Callable[[Any], bytes]


def _fixed(fmt: struct.Struct) -> Callable[[int], bool]:
    return lambda size: size == fmt.size


_FEEDBACK: dict[int, _SubCodec] = {
    ID_BASIC: _SubCodec("basic", _fixed(BASIC_FMT), _dec_basic, _enc_basic),
    ID_DOCKING_IR: _SubCodec("docking_ir", _fixed(DOCKING_IR_FMT),
                             lambda b: DockingIR(*DOCKING_IR_FMT.unpack(b)),
                             lambda x: pack(DOCKING_IR_FMT, x.right, x.centre, x.left)),
    ID_INERTIAL: _SubCodec("inertial", _fixed(INERTIAL_FMT), _dec_inertial, _enc_inertial),
    ID_CLIFF_ADC: _SubCodec("cliff_adc", _fixed(CLIFF_ADC_FMT),
                            lambda b: CliffADC(*CLIFF_ADC_FMT.unpack(b)),
                            lambda x: pack(CLIFF_ADC_FMT, x.right, x.centre, x.left)),
    ID_MOTOR_CURRENT: _SubCodec("motor_current", _fixed(MOTOR_CURRENT_FMT), _dec_motor_current,
                                _enc_motor_current),
    ID_HARDWARE_VERSION: _SubCodec("hardware_version", _fixed(VERSION_FMT),
                                   _dec_version(HardwareVersion), _enc_version),
    ID_FIRMWARE_VERSION: _SubCodec("firmware_version", _fixed(VERSION_FMT),
                                   _dec_version(FirmwareVersion), _enc_version),
    ID_RAW_GYRO: _SubCodec("raw_gyro", _gyro_ok, _dec_raw_gyro, _enc_raw_gyro),
    ID_GPIO: _SubCodec("gpio", _fixed(GPIO_FMT), _dec_gpio,
                       lambda x: pack(GPIO_FMT, x.digital, *x.analog)),
    ID_UNIQUE_ID: _SubCodec("unique_id", _fixed(UNIQUE_ID_FMT),
                            lambda b: UniqueDeviceId(UNIQUE_ID_FMT.unpack(b)),
                            lambda x: pack(UNIQUE_ID_FMT, *x.parts)),
    ID_CONTROLLER_INFO: _SubCodec("controller_info", _fixed(CONTROLLER_FMT), _dec_controller,
                                  _enc_controller),
}


_FEEDBACK_IN_ID_ORDER = sorted(_FEEDBACK.items())  # the order sub-payloads go on the wire


def decode_feedback(data: bytes) -> Feedback:
    """Decode one feedback datagram; raise CodecError for anything malformed.

    Unknown IDs are skipped and listed (in wire order) in ``unknown_ids``. When a known ID
    occurs twice, the last occurrence wins. A datagram with LEN 0 is a valid empty Feedback.
    Four bytes after the checksum are a bridge's sync timestamp (the course's newer client
    library reads a u32 there) and are ignored.
    """
    data = bytes(data)
    if len(data) < 2:
        raise CodecError(f"feedback datagram too short ({len(data)} bytes)")
    if len(data) == data[0] + 2 + SYNC_STAMP_SIZE:
        data = data[:-SYNC_STAMP_SIZE]
    if data[0] != len(data) - 2:
        raise CodecError(f"LEN {data[0]} does not match datagram of {len(data)} bytes")
    if xor(data) != 0:
        raise CodecError("feedback checksum mismatch")
    values: dict[str, Any] = {}
    unknown: list[int] = []
    for sub_id, body in split_subpayloads(data[1:-1]):
        codec = _FEEDBACK.get(sub_id)
        if codec is None:
            unknown.append(sub_id)
            continue
        if not codec.size_ok(len(body)):
            raise CodecError(f"sub-payload 0x{sub_id:02X} has wrong size {len(body)}")
        values[codec.field] = codec.decode(body)
    return Feedback(**values, unknown_ids=tuple(unknown))


def encode_feedback(feedback: Feedback) -> bytes:
    """Encode a feedback datagram (present sub-payloads in ascending ID order).

    Values are rounded to the nearest wire unit; unused bytes are zero; ``unknown_ids`` is
    not encoded (their content is unknown). CodecError when a value or the payload is too big.
    """
    present = ((sub_id, codec, getattr(feedback, codec.field)) for sub_id, codec in _FEEDBACK_IN_ID_ORDER)
    return frame(b"".join(sub(sub_id, codec.encode(value)) for sub_id, codec, value in present if value is not None))
