"""The project's own PyTorch implementation of `eda bench`'s workloads, at the same sizes, for
side-by-side timings (`eda bench --compare-torch` on the CPU, scripts/gpu/run.sh on a GPU).

Shapes are NetConfig::default() and IqlNetConfig::default(): |A| = 6, |S| = 17; the BDM has
action/state/time widths 128/96/32, hidden 256, 3 residual blocks x4, LayerNorm, SiLU,
dropout 0.1 when training; IQL has 256-256 ReLU MLPs for V, Q1, Q2. Each row is one call of
what `eda bench` times under the same name:

- f32 GEMM [2048, 256] x [256, 1024];
- BDM train step at batch 256 and 2048: energy f(a_t, s, t), eps = -sigma df/da_t by autograd
  with create_graph, the (M4) loss, Adam (double backward, as the official code);
- alignment step (M7) at 256 states x K = 16: logits beta (f_pi - f_mu) on 4096 noised
  candidates (mu without a graph), the value loss against softmax labels, backward through pi,
  Adam;
- IQL update at batch 256: the expectile V step against min of the target Qs, the twin-Q TD
  step against r + gamma V(s'), one Adam over all three networks as eda's, the target EMA;
- BDM sampling of 256 states x 16 actions with 15 model evaluations (energy and its action
  gradient each, no graph kept), the DPM-Solver's cost.

Prints a Markdown table of median milliseconds, or with --json one JSON object
{"torch": version, "threads": n, "rows": [{"name", "ms"}]}.
Usage: python3 torch_bench.py [--device cpu|cuda] [--threads N] [--json]
"""
import argparse
import json
import math
import time

import torch
from torch import nn


class Bdm(nn.Module):
    def __init__(self, a=6, s=17, aw=128, sw=96, ff=16, hidden=256, blocks=3, expansion=4, dropout=0.1):
        super().__init__()
        self.register_buffer("freq", torch.randn(1, ff) * 30.0)
        self.action, self.state = nn.Linear(a, aw), nn.Linear(s, sw)
        self.time = nn.Sequential(nn.Linear(2 * ff, 2 * ff), nn.SiLU(), nn.Linear(2 * ff, 2 * ff))
        self.input = nn.Linear(hidden, hidden)
        self.blocks = nn.ModuleList(
            nn.ModuleDict({"drop": nn.Dropout(dropout), "norm": nn.LayerNorm(hidden), "up": nn.Linear(hidden, expansion * hidden), "down": nn.Linear(expansion * hidden, hidden)})
            for _ in range(blocks)
        )
        self.head = nn.Linear(hidden, 1)

    def forward(self, a, s, t):
        phase = 2 * math.pi * t @ self.freq
        x = torch.cat([self.action(a), self.state(s), self.time(torch.cat([phase.sin(), phase.cos()], 1))], 1)
        x = self.input(x)
        for b in self.blocks:
            x = x + b["down"](nn.functional.silu(b["up"](b["norm"](b["drop"](x)))))
        return self.head(nn.functional.silu(x))


def mlp(sizes):
    layers = []
    for i, (n_in, n_out) in enumerate(zip(sizes, sizes[1:])):
        layers.append(nn.Linear(n_in, n_out))
        if i + 2 < len(sizes):
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


def sigma_alpha(t):
    log_alpha = -0.25 * t**2 * (20.0 - 0.1) - 0.5 * t * 0.1
    alpha = log_alpha.exp()
    return (1 - alpha**2).sqrt(), alpha


def median_ms(fn, device, warmup=2, reps=7):
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(reps):
        if device.type == "cuda":
            torch.cuda.synchronize()
        start = time.perf_counter()
        fn()
        if device.type == "cuda":
            torch.cuda.synchronize()
        times.append(1e3 * (time.perf_counter() - start))
    return sorted(times)[len(times) // 2]


def workloads(device):
    torch.manual_seed(0)
    model = Bdm().to(device)
    adam = torch.optim.Adam(model.parameters(), lr=3e-4)

    def gemm(m=2048, k=256, n=1024):
        a, b = torch.randn(m, k, device=device), torch.randn(k, n, device=device)
        return lambda: a @ b

    def train_step(batch):
        def step():
            a0, s = torch.randn(batch, 6, device=device).clamp(-1, 1), torch.randn(batch, 17, device=device)
            t = torch.rand(batch, 1, device=device) * (1 - 1e-3) + 1e-3
            sigma, alpha = sigma_alpha(t)
            eps = torch.randn_like(a0)
            at = (alpha * a0 + sigma * eps).requires_grad_(True)
            f = model(at, s, t).sum()
            (grad,) = torch.autograd.grad(f, at, create_graph=True)
            loss = ((-sigma * grad - eps) ** 2).sum(1).mean()
            adam.zero_grad()
            loss.backward()
            adam.step()

        return step

    mu = Bdm().to(device).eval()
    pi = Bdm().to(device).eval()
    pi.load_state_dict(mu.state_dict())
    for p in mu.parameters():
        p.requires_grad_(False)
    align_adam = torch.optim.Adam(pi.parameters(), lr=1e-4)

    def align_step(states=256, k=16, beta=1.0, alpha_e=3.0):
        s = torch.randn(states, 1, 17, device=device).expand(states, k, 17).reshape(-1, 17)
        a0 = torch.randn(states * k, 6, device=device).clamp(-1, 1)
        t = (torch.rand(states, 1, 1, device=device) * (1 - 1e-3) + 1e-3).expand(states, k, 1).reshape(-1, 1)
        sigma, alpha = sigma_alpha(t)
        at = alpha * a0 + sigma * torch.randn_like(a0)
        labels = torch.softmax(alpha_e * torch.randn(states, k, device=device), 1)
        with torch.no_grad():
            f_mu = mu(at, s, t)
        logits = beta * (pi(at, s, t) - f_mu).reshape(states, k)
        loss = -(labels * torch.log_softmax(logits, 1)).sum(1).mean()
        align_adam.zero_grad()
        loss.backward()
        align_adam.step()

    v, q1, q2 = mlp([17, 256, 256, 1]).to(device), mlp([23, 256, 256, 1]).to(device), mlp([23, 256, 256, 1]).to(device)
    q1_target, q2_target = mlp([23, 256, 256, 1]).to(device), mlp([23, 256, 256, 1]).to(device)
    q1_target.load_state_dict(q1.state_dict())
    q2_target.load_state_dict(q2.state_dict())
    for p in list(q1_target.parameters()) + list(q2_target.parameters()):
        p.requires_grad_(False)
    iql_adam = torch.optim.Adam(list(v.parameters()) + list(q1.parameters()) + list(q2.parameters()), lr=3e-4)

    def iql_update(batch=256, tau=0.7, gamma=0.99, rate=0.005):
        s, s_next = torch.randn(batch, 17, device=device), torch.randn(batch, 17, device=device)
        a, r = torch.randn(batch, 6, device=device).clamp(-1, 1), torch.randn(batch, device=device)
        sa = torch.cat([s, a], 1)
        with torch.no_grad():
            q_min = torch.min(q1_target(sa), q2_target(sa)).squeeze(1)
        u = q_min - v(s).squeeze(1)
        value_loss = ((tau - (u < 0).float()).abs() * u**2).mean()
        iql_adam.zero_grad()
        value_loss.backward()
        iql_adam.step()
        with torch.no_grad():
            y = r + gamma * v(s_next).squeeze(1)
        td = 0.5 * (((q1(sa).squeeze(1) - y) ** 2).mean() + ((q2(sa).squeeze(1) - y) ** 2).mean())
        iql_adam.zero_grad()
        td.backward()
        iql_adam.step()
        with torch.no_grad():
            for online, target in ((q1, q1_target), (q2, q2_target)):
                for p, p_target in zip(online.parameters(), target.parameters()):
                    p_target.lerp_(p, rate)

    def sample(states=256, k=16, nfe=15):
        s = torch.randn(states * k, 17, device=device)
        x = torch.randn(states * k, 6, device=device)
        for i in range(nfe):
            t = torch.full((states * k, 1), 1.0 - i / nfe, device=device)
            x = x.detach().requires_grad_(True)
            (grad,) = torch.autograd.grad(mu(x, s, t).sum(), x)
            x = x + 0.01 * grad
        return x.detach()

    return [
        ("f32 GEMM 2048x256 @ 256x1024", gemm(), 10),
        ("BDM train step, batch 256", train_step(256), 7),
        ("BDM train step, batch 2048", train_step(2048), 5),
        ("alignment step (M7), 256 states x K = 16", align_step, 5),
        ("IQL update (V, twin Q, EMA), batch 256", iql_update, 15),
        ("BDM sampling 256 states x 16 actions, 15 NFE", sample, 3),
    ]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--device", default="cuda" if torch.cuda.is_available() else "cpu")
    parser.add_argument("--threads", type=int, default=0, help="intra-op threads on the CPU (0: torch's default)")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    device = torch.device(args.device)
    if args.threads > 0:
        torch.set_num_threads(args.threads)
    rows = [{"name": name, "ms": median_ms(fn, device, reps=reps)} for name, fn, reps in workloads(device)]
    if args.json:
        print(json.dumps({"torch": torch.__version__, "threads": torch.get_num_threads(), "rows": rows}))
        return
    print(f"PyTorch {torch.__version__}, device {device}, {torch.get_num_threads()} threads\n")
    print("| what | ms |\n|---|---:|")
    for row in rows:
        print(f"| {row['name']} | {row['ms']:.2f} |")


if __name__ == "__main__":
    main()
