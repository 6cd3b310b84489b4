"""Forward pass of an sgad residual-MLP checkpoint with h5py + numpy (docs/checkpoint.md).
Usage: checkpoint_forward.py CKPT.h5 INPUTS.h5  (INPUTS: x (A*H,B), obs (O*To,B), level (1,B));
prints the network output (A*H, B) row by row."""
import sys, h5py, numpy as np
P = h5py.File(sys.argv[1], "r")["ema"]; I = h5py.File(sys.argv[2], "r")
lin = lambda n, x: P[n + "/weight"][()] @ x + P[n + "/bias"][()][:, None]
mish = lambda x: x * np.tanh(np.logaddexp(0, x))
x, obs, level = I["x"][()], I["obs"][()], I["level"][()]
half = P["time/fc1/weight"].shape[1] // 2; f = np.exp(-np.log(10000) * np.arange(half) / (half - 1))
emb = np.concatenate([np.sin(f[:, None] * level), np.cos(f[:, None] * level)])
cond = mish(np.concatenate([lin("time/fc2", mish(lin("time/fc1", emb))), obs]))
h = lin("input", x)
for k in range(len(P["blocks"])):
    film, w = lin(f"blocks/{k}/film", cond), h.shape[0]
    h = h + mish(lin(f"blocks/{k}/fc2", (1 + film[:w]) * mish(lin(f"blocks/{k}/fc1", h)) + film[w:]))
np.savetxt(sys.stdout, lin("output", h), fmt="%.9g")
