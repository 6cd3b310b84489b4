"""Forward pass of an sgad unet1d checkpoint with h5py + numpy, one sample at a time
(docs/checkpoint.md). Usage: checkpoint_forward_unet.py CKPT.h5 INPUTS.h5 (INPUTS: x (D*H,B),
obs (O*To,B), level (1,B)); prints the network output (D*H, B) row by row."""
import re, sys, h5py, numpy as np
F = h5py.File(sys.argv[1], "r"); P = F["ema"]; I = h5py.File(sys.argv[2], "r")
cfg = F.attrs["config"]; cfg = cfg.decode() if isinstance(cfg, bytes) else cfg
G = int(re.search(r"n_groups: (\d+)", cfg).group(1))
W = lambda n: P[n + "/weight"][()]
B = lambda n: P[n + "/bias"][()]
mish = lambda x: x * np.tanh(np.logaddexp(0, x))

def conv(n, x, stride=1):  # x (cin, L); stored (cout, K*cin) is PyTorch's (cout, cin, K) permuted
    w = W(n); cout, cin = w.shape[0], x.shape[0]; k = w.shape[1] // cin; p = k // 2
    w = w.reshape(cout, k, cin).transpose(0, 2, 1)
    xp = np.pad(x, ((0, 0), (p, p))); lout = (x.shape[1] + 2 * p - k) // stride + 1
    cols = [np.einsum("oik,ik->o", w, xp[:, l * stride:l * stride + k]) for l in range(lout)]
    return np.stack(cols, 1) + B(n)[:, None]

def block(conv_name, norm_name, x):  # Conv1d -> GroupNorm -> Mish
    h = conv(conv_name, x); g = h.reshape(G, -1)
    g = (g - g.mean(1, keepdims=True)) / np.sqrt(g.var(1, keepdims=True) + 1e-5)
    return mish(W(norm_name)[:, None] * g.reshape(h.shape) + B(norm_name)[:, None])

def res(n, x, c):  # conditional residual block, c the activated condition of the sample
    h = block(n + "/conv0", n + "/norm0", x)
    f = W(n + "/film") @ c + B(n + "/film"); co = h.shape[0]
    h = block(n + "/conv1", n + "/norm1", f[:co, None] * h + f[co:, None])
    return h + (conv(n + "/residual", x) if n + "/residual" in P else x)

x, obs, level = I["x"][()], I["obs"][()], I["level"][()]
half = P["time/fc1/weight"].shape[1] // 2; f = np.exp(-np.log(10000) * np.arange(half) / (half - 1))
emb = np.concatenate([np.sin(f[:, None] * level), np.cos(f[:, None] * level)])
t = W("time/fc2") @ mish(W("time/fc1") @ emb + B("time/fc1")[:, None]) + B("time/fc2")[:, None]
cond = mish(np.concatenate([t, obs]))
n, D, out = len(P["down"]), W("final/out").shape[0], []
for b in range(x.shape[1]):
    c, h, skips = cond[:, b], x[:, b].reshape(-1, D).T, []  # h: (D, H)
    for i in range(n):
        h = res(f"down/{i}/res/1", res(f"down/{i}/res/0", h, c), c); skips.append(h)
        if i < n - 1: h = conv(f"down/{i}/downsample", h, 2)
    h = res("mid/1", res("mid/0", h, c), c)
    for u in range(n - 1):  # skip 0 is not used
        h = np.concatenate([h, skips[n - 1 - u]])
        h = res(f"up/{u}/res/1", res(f"up/{u}/res/0", h, c), c)
        h = conv(f"up/{u}/upsample", np.repeat(h, 2, axis=1))
    out.append(conv("final/out", block("final/conv", "final/norm", h)).T.reshape(-1))
np.savetxt(sys.stdout, np.stack(out, 1), fmt="%.9g")
