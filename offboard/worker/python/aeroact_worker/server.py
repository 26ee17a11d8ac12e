"""The worker's REP loop: one Request in, one Reply out, errors reported in the reply."""
import collections
import sys
import time

import numpy as np
import zmq

from . import aeroact_worker_pb2 as pb
from .model import Frame, Observation

PROTOCOL_VERSION = pb.PROTOCOL_VERSION
MAX_CONTEXTS = 8  # the service's contexts live for one sample; keep a few in case of retries


def _chunk(values, model):
    x = np.asarray(values, dtype=np.float64)
    expected = model.num_actions * model.action_dim
    if x.size != expected:
        raise ValueError(f"chunk of {x.size} values, expected {expected}")
    return x.reshape(model.num_actions, model.action_dim)


class _FrameCache:
    """Each vehicle's frames by capture stamp, as the service sent them (each once)."""

    def __init__(self):
        self.frames = {}  # vehicle -> {stamp: Frame}

    def resolve(self, e):
        held = self.frames.setdefault(e.vehicle_id, {})
        for f in e.frames:
            held[f.stamp_ns] = Frame(f.stamp_ns, f.width, f.height, bytes(f.jpeg))
        missing = [s for s in e.history_ns if s not in held]
        if missing:
            raise KeyError(f"frame {missing[0]} not cached (send it again)")
        out = [held[s] for s in e.history_ns]
        if e.history_ns:  # drop what the history has moved past
            oldest = min(e.history_ns)
            for s in [s for s in held if s < oldest]:
                del held[s]
        return out


def _observation(e, frames):
    return Observation(
        vehicle_id=e.vehicle_id, t_obs_ns=e.t_obs_ns,
        frames=frames,
        padded=e.padded, proprioception=np.asarray(e.proprioception), position=np.asarray(e.position),
        orientation=np.asarray(e.orientation), velocity=np.asarray(e.velocity),
        acceleration=np.asarray(e.acceleration), instruction=e.instruction, task_kind=e.task_kind)


class _Handler:
    def __init__(self, model, delay_s=0.0):
        self.model = model
        self.delay_s = delay_s  # emulated encoder latency (SITL)
        self.contexts = collections.OrderedDict()
        self.next_context = 1
        self.frames = _FrameCache()

    def handle(self, request):
        reply = pb.Reply(id=request.id)
        kind = request.WhichOneof("call")
        started = time.perf_counter()
        try:
            if kind == "hello":
                reply.hello.protocol_version = PROTOCOL_VERSION
                reply.hello.model_id = self.model.model_id
                reply.hello.supports_vjp = bool(self.model.supports_vjp)
                reply.hello.num_actions = self.model.num_actions
                reply.hello.action_dim = self.model.action_dim
            elif kind == "encode":
                if self.delay_s > 0:
                    time.sleep(self.delay_s)  # counted as compute: it emulates the encoder
                obs = _observation(request.encode, self.frames.resolve(request.encode))
                ctx = self.model.encode(obs)
                cid = self.next_context
                self.next_context += 1
                self.contexts[cid] = ctx
                while len(self.contexts) > MAX_CONTEXTS:
                    self.contexts.popitem(last=False)
                reply.encode.context_id = cid
            elif kind in ("velocity", "vjp"):
                call = getattr(request, kind)
                if call.context_id not in self.contexts:
                    raise KeyError(f"unknown context {call.context_id} (expired or from before a restart)")
                ctx = self.contexts[call.context_id]
                x = _chunk(call.x, self.model)
                if kind == "velocity":
                    out = self.model.velocity(ctx, x, call.sigma)
                else:
                    out = self.model.vjp(ctx, x, call.sigma, _chunk(call.cotangent, self.model))
                out = np.asarray(out, dtype=np.float64)
                if out.shape != x.shape:
                    raise ValueError(f"model returned shape {out.shape}, expected {x.shape}")
                reply.array.values.extend(out.ravel().tolist())
            else:
                raise ValueError(f"unknown call '{kind}'")
        except Exception as exc:  # the service sees why; the worker keeps serving
            reply.ClearField("result")
            reply.error = f"{type(exc).__name__}: {exc}"
        reply.compute_s = time.perf_counter() - started
        return reply


def serve(model, endpoint, delay_s=0.0, log=lambda *a: print(*a, file=sys.stderr, flush=True), max_requests=None):
    """Serves `model` on `endpoint` (e.g. tcp://0.0.0.0:5555) until interrupted."""
    ctx = zmq.Context.instance()
    sock = ctx.socket(zmq.REP)
    sock.setsockopt(zmq.LINGER, 0)
    sock.bind(endpoint)
    handler = _Handler(model, delay_s)
    log(f"aeroact worker: serving '{model.model_id}' on {endpoint} (protocol {PROTOCOL_VERSION})")
    served = 0
    try:
        while max_requests is None or served < max_requests:
            data = sock.recv()
            request = pb.Request()
            try:
                request.ParseFromString(data)
            except Exception as exc:
                sock.send(pb.Reply(error=f"request of {len(data)} bytes does not parse: {exc}").SerializeToString())
                continue
            sock.send(handler.handle(request).SerializeToString())
            served += 1
    except KeyboardInterrupt:
        pass
    finally:
        sock.close(0)
