"""AeroAct model workers: run a policy model in its own process (e.g. on the GPU machine) and
serve it to the inference service over ZeroMQ + Protobuf (offboard/worker/proto/aeroact_worker.proto).

Wrap your model by subclassing Model and calling serve():

    from aeroact_worker import Model, serve

    class MyWam(Model):
        model_id = "my-wam-1.3b"
        supports_vjp = False
        def encode(self, obs):            # obs: Observation (frames as JPEG bytes, state, text)
            return my_encoder(obs)         # any Python object: the context
        def velocity(self, context, x, sigma):   # x: (24, 9) float64 array, sigma in [0, 1)
            return my_action_head(context, x, sigma)  # (24, 9): E[a - x0 | x_sigma]

    serve(MyWam(), "tcp://0.0.0.0:5555")

The service owns the Euler loop, guidance and the time convention (sigma = 0 noise, sigma = 1 data,
x_sigma = (1 - sigma) x0 + sigma a): return the velocity in that convention (a model trained with
t = 1 as noise returns -v(x, 1 - sigma)).
"""
from .model import Model, Observation, Frame
from .server import serve, PROTOCOL_VERSION

__all__ = ["Model", "Observation", "Frame", "serve", "PROTOCOL_VERSION"]
