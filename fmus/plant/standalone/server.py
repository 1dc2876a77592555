"""The plant process of the self-contained plant FMU: the FMU's C library (``plant_process.c``)
starts it with the Python the FMU carries and forwards every FMI call to it over a socket.

    python -I server.py FD FMI_VERSION RESOURCES

It hosts the very slave class of the slim FMU (``fmus.plant.plant_fmu.Plant``, FMI 2.0, or
``fmus.plant.plant_fmu3.Plant``, FMI 3.0), called as pythonfmu's library calls it, so the
misuse policy (:class:`fmus.plant.safe_slave.SafePolicy`) and every message are the slim
FMU's. A call's status is the worst of the status the call returned and the statuses logged
during it (what the slim FMU's status shim returns); an exception, which the policy never
lets out, would be Fatal. The process ends when its socket closes (the instance freed, the
host gone).

Frames, little-endian: a request is ``u32 length, u32 op, fields``; a reply is ``u32 length,
i32 status, u32 n, n x (i32 status, str category, str message), payload``; a str or a byte
string is ``u32 length, bytes``. The fields and payloads of each op are in :data:`OPS` and
``plant_process.h``.
"""

from __future__ import annotations

import os
import struct
import sys

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
# ops (plant_process.h has the same numbers)
(INSTANTIATE, SETUP, ENTER_INIT, EXIT_INIT, DO_STEP, TERMINATE, RESET, GET, SET, GET_STATE,
 SET_STATE, FREE_STATE, SERIALIZE, DESERIALIZE, FREE) = range(1, 16)
REAL, INTEGER, BOOLEAN, STRING = range(4)


def _read_exact(fd: int, n: int) -> bytes | None:
    chunks, got = [], 0
    while got < n:
        b = os.read(fd, n - got)
        if not b:
            return None
        chunks.append(b)
        got += len(b)
    return b"".join(chunks)


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


class Reader:
    def __init__(self, data: bytes):
        self.data, self.pos = data, 0

    def take(self, fmt: str):
        vals = struct.unpack_from("<" + fmt, self.data, self.pos)
        self.pos += struct.calcsize("<" + fmt)
        return vals

    def u32(self) -> int:
        return self.take("I")[0]

    def f64(self) -> float:
        return self.take("d")[0]

    def blob(self) -> bytes:
        n = self.u32()
        b = self.data[self.pos:self.pos + n]
        self.pos += n
        return b

    def str(self) -> str:
        return self.blob().decode("utf-8", "replace")


def _blob(b: bytes) -> bytes:
    return struct.pack("<I", len(b)) + b


class Server:
    """One FMU instance: the slave, its FMU states by id, and the op dispatch."""

    def __init__(self, fmi_version: int, resources: str):
        self.version = fmi_version
        self.resources = resources
        if fmi_version == 2:
            from fmus.plant.plant_fmu import Plant
        else:
            from fmus.plant.plant_fmu3 import Plant
        self.cls = Plant
        self.slave = None
        self.kwargs: dict = {}
        self.states: dict[int, object] = {}
        self.next_state = 1

    # ---- the calls, as pythonfmu's library makes them --------------------------------------
    def instantiate(self, r: Reader) -> bytes:
        name, visible = r.str(), bool(r.u32())
        self.kwargs = dict(instance_name=name, resources=self.resources, visible=visible)
        self.slave = self.cls(**self.kwargs)
        return b""

    def setup(self, r: Reader):
        tol_defined, tol, t0, stop_defined, t1 = r.take("IddId")
        if self.version == 2:
            self.slave.setup_experiment(t0, t1 if stop_defined else None,
                                        tol if tol_defined else None)
        else:
            self.slave.setup_experiment(t0)
        return b""

    def enter_init(self, r: Reader):
        if self.version == 3:  # fmi3EnterInitializationMode carries the experiment
            from fmus.plant.safe_slave import INSTANTIATED

            tol_defined, tol, t0, stop_defined, t1 = r.take("IddId")
            if self.slave._mode == INSTANTIATED:
                self.slave.setup_experiment(t0)
        self.slave.enter_initialization_mode()
        return b""

    def exit_init(self, r: Reader):
        self.slave.exit_initialization_mode()
        return b""

    def do_step(self, r: Reader):
        t, h = r.take("dd")
        res = self.slave.do_step(t, h)
        if self.version == 2:
            return DISCARD if res is False else OK
        return int(res.status)

    def terminate(self, r: Reader):
        self.slave.terminate()
        return b""

    def reset(self, r: Reader):
        """Back to instantiated, as a fresh instance (pythonfmu makes a new slave)."""
        old, self.slave = self.slave, None
        if old is not None:
            old.release()
            self._log(old)  # nothing is expected; a message is not lost
        self.slave = self.cls(**self.kwargs)
        return b""

    GETTERS = {2: ("get_real", "get_integer", "get_boolean", "get_string"),
               3: ("get_float64", "get_int32", "get_boolean", "get_string")}
    SETTERS = {2: ("set_real", "set_integer", "set_boolean", "set_string"),
               3: ("set_float64", "set_int32", "set_boolean", "set_string")}

    def get(self, r: Reader):
        kind, n = r.take("II")
        vrs = list(r.take(f"{n}I"))
        values = getattr(self.slave, self.GETTERS[self.version][kind])(vrs)
        if kind == REAL:
            return struct.pack(f"<{n}d", *map(float, values))
        if kind in (INTEGER, BOOLEAN):
            return struct.pack(f"<{n}i", *(int(v) for v in values))
        return b"".join(_blob(str(v).encode()) for v in values)

    def set(self, r: Reader):
        kind, n = r.take("II")
        vrs = list(r.take(f"{n}I"))
        if kind == REAL:
            values = list(r.take(f"{n}d"))
        elif kind == INTEGER:
            values = list(r.take(f"{n}i"))
        elif kind == BOOLEAN:
            values = [bool(v) for v in r.take(f"{n}i")]
        else:
            values = [r.str() for _ in range(n)]
        getattr(self.slave, self.SETTERS[self.version][kind])(vrs, values)
        return b""

    def get_state(self, r: Reader):
        sid = r.u32()
        state = self.slave._get_fmu_state()
        if not sid:
            sid, self.next_state = self.next_state, self.next_state + 1
        self.states[sid] = state
        return struct.pack("<I", sid)

    def set_state(self, r: Reader):
        sid = r.u32()
        if sid not in self.states:
            self.slave.error(f"fmi{self.version}Set{self.slave.STATE}: not a state of this "
                             f"FMU")
            return b""
        self.slave._set_fmu_state(self.states[sid])
        return b""

    def free_state(self, r: Reader):
        self.states.pop(r.u32(), None)
        return b""

    def serialize(self, r: Reader):
        sid = r.u32()
        if sid not in self.states:
            self.slave.error(f"fmi{self.version}Serialize{self.slave.STATE}: not a state of "
                             f"this FMU")
            return _blob(b"")
        return _blob(self.cls._fmu_state_to_bytes(self.states[sid]))

    def deserialize(self, r: Reader):
        state = self.cls._fmu_state_from_bytes(r.blob())
        sid, self.next_state = self.next_state, self.next_state + 1
        self.states[sid] = state
        return struct.pack("<I", sid)

    def free(self, r: Reader):
        if self.slave is not None:
            self.slave.release()
        return b""

    # ---- the loop --------------------------------------------------------------------------
    def _log(self, slave) -> list[tuple[int, str, str]]:
        if slave is None:
            return []
        queue = slave.log_queue
        msgs = [(int(m.status), str(m.category), str(m.msg)) for m in queue]
        queue.clear()
        return msgs

    def handle(self, op: int, r: Reader) -> tuple[int, list, bytes]:
        fn = DISPATCH.get(op)
        if fn is None:
            return FATAL, [(FATAL, "logStatusFatal", f"unknown request {op}")], b""
        if self.slave is None and op not in (INSTANTIATE, FREE):
            return ERROR, [(ERROR, "logStatusError", "the instance was not instantiated")], b""
        status, logs = OK, []
        try:
            out = fn(self, r)
        except Exception as exc:  # noqa: BLE001 - the policy never raises: a broken FMU
            import traceback

            logs = [(FATAL, "logStatusFatal",
                     f"plant process: {type(exc).__name__}: {exc}\n{traceback.format_exc()}")]
            status, out = FATAL, b""
        if isinstance(out, int):  # a step's own status
            status, out = max(status, out), b""
        logs = self._log(self.slave) + logs
        for s, _, _ in logs:
            status = max(status, s)
        return status, logs, out


DISPATCH = {INSTANTIATE: Server.instantiate, SETUP: Server.setup, ENTER_INIT: Server.enter_init,
            EXIT_INIT: Server.exit_init, DO_STEP: Server.do_step, TERMINATE: Server.terminate,
            RESET: Server.reset, GET: Server.get, SET: Server.set, GET_STATE: Server.get_state,
            SET_STATE: Server.set_state, FREE_STATE: Server.free_state,
            SERIALIZE: Server.serialize, DESERIALIZE: Server.deserialize, FREE: Server.free}


def reply(fd: int, status: int, logs, payload: bytes) -> None:
    body = [struct.pack("<iI", status, len(logs))]
    for s, cat, msg in logs:
        body.append(struct.pack("<i", s) + _blob(cat.encode()) + _blob(msg.encode()))
    body.append(payload)
    data = b"".join(body)
    _write_all(fd, struct.pack("<I", len(data)) + data)


def serve(fd: int, fmi_version: int, resources: str) -> int:
    try:
        server = Server(fmi_version, resources)
    except BaseException as exc:  # noqa: BLE001 - said to the host, then the process ends
        import traceback

        head = _read_exact(fd, 4)
        if head is not None:
            _read_exact(fd, struct.unpack("<I", head)[0])
            reply(fd, FATAL, [(FATAL, "logStatusFatal",
                               f"the plant process could not load the plant: "
                               f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}")], b"")
        return 1
    while True:
        head = _read_exact(fd, 4)
        if head is None:  # the instance was freed or the host is gone
            break
        body = _read_exact(fd, struct.unpack("<I", head)[0])
        if body is None:
            break
        r = Reader(body)
        op = r.u32()
        status, logs, payload = server.handle(op, r)
        try:
            reply(fd, status, logs, payload)
        except OSError:
            break
        if op == FREE:
            break
    return 0


def main(argv: list[str]) -> int:
    fd, version, resources = int(argv[1]), int(argv[2]), argv[3]
    sys.path.insert(0, resources)  # models, fmus.plant
    return serve(fd, version, resources)


if __name__ == "__main__":
    code = main(sys.argv)
    # the plant is released (FREE) or its host is gone: end without the interpreter's
    # finalisation (nothing is left to flush, and it takes ~0.3 s with exudyn and numpy)
    sys.stderr.flush()
    os._exit(code)
