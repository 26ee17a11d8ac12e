"""The worker's REP loop: one Request in, one Reply out, errors reported in the reply."""
import collections
import sys
import time

import numpy as np
import zmq

from . import aeroact_worker_pb2 as pb
from .model import Frame, Observation, PlanStart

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
        acceleration=np.asarray(e.acceleration), instruction=e.instruction, task_kind=e.task_kind,
        plan=PlanStart(t_exec_ns=e.plan.t_exec_ns, position=np.asarray(e.plan.position),
                       velocity=np.asarray(e.plan.velocity), acceleration=np.asarray(e.plan.acceleration),
                       yaw=e.plan.yaw) if e.HasField("plan") else None)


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
                reply.hello.supports_batch = True
            elif kind == "encode":
                reply.encode.context_id = self._encode([request.encode])[0]
            elif kind in ("velocity", "vjp"):
                out = self._field(kind, [getattr(request, kind)])[0]
                reply.array.values.extend(out.ravel().tolist())
            elif kind == "batch":
                self._batch(request.batch, reply.batch)
            else:
                raise ValueError(f"unknown call '{kind}'")
        except Exception as exc:  # the service sees why; the worker keeps serving
            reply.ClearField("result")
            reply.error = f"{type(exc).__name__}: {exc}"
        reply.compute_s = time.perf_counter() - started
        return reply

    def _encode(self, calls):
        """Contexts for Encode calls, the model's encode_batch called once (one emulated delay)."""
        if self.delay_s > 0:
            time.sleep(self.delay_s)  # counted as compute: it emulates the encoder (a batch in one pass)
        observations = [_observation(e, self.frames.resolve(e)) for e in calls]
        contexts = self.model.encode_batch(observations)
        ids = []
        for ctx in contexts:
            cid = self.next_context
            self.next_context += 1
            self.contexts[cid] = ctx
            ids.append(cid)
        while len(self.contexts) > max(MAX_CONTEXTS, 2 * len(calls)):
            self.contexts.popitem(last=False)
        return ids

    def _field(self, kind, calls):
        """Velocity (or VJP) calls answered with one call of the model's batched form."""
        contexts = []
        for call in calls:
            if call.context_id not in self.contexts:
                raise KeyError(f"unknown context {call.context_id} (expired or from before a restart)")
            contexts.append(self.contexts[call.context_id])
        xs = [_chunk(call.x, self.model) for call in calls]
        sigma = calls[0].sigma
        if any(call.sigma != sigma for call in calls):
            raise ValueError("a batch mixes sigma values")
        if kind == "velocity":
            outs = self.model.velocity_batch(contexts, xs, sigma)
        else:
            outs = self.model.vjp_batch(contexts, xs, sigma, [_chunk(c.cotangent, self.model) for c in calls])
        outs = [np.asarray(o, dtype=np.float64) for o in outs]
        if len(outs) != len(xs):
            raise ValueError(f"model returned {len(outs)} chunks for a batch of {len(xs)}")
        for o, x in zip(outs, xs):
            if o.shape != x.shape:
                raise ValueError(f"model returned shape {o.shape}, expected {x.shape}")
        return outs

    def _batch(self, batch, out):
        """A Batch: one Reply per item; a failing model call fails every item with its reason."""
        lists = [(name, list(getattr(batch, name))) for name in ("encode", "velocity", "vjp")]
        filled = [(name, calls) for name, calls in lists if calls]
        if len(filled) != 1:
            raise ValueError("a batch must fill exactly one of encode, velocity, vjp")
        name, calls = filled[0]
        if name == "encode":
            for cid in self._encode(calls):
                out.replies.add().encode.context_id = cid
        else:
            for o in self._field(name, calls):
                out.replies.add().array.values.extend(o.ravel().tolist())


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
