"""PyTorch timings of the same BDM shapes as `eda bench` (NetConfig::default(): |A| = 6,
|S| = 17, action/state/time widths 128/96/32, hidden 256, 3 residual blocks x4, LayerNorm,
dropout 0.1), for a side-by-side comparison on one GPU:

- BDM train step at batch 2048: energy f(a_t, s, t), eps = -sigma df/da_t by autograd with
  create_graph, (M4) loss, Adam step (double backward, as the official code);
- alignment step at 256 states x K = 16: logits beta (f_pi - f_mu) on 4096 noised candidates,
  the value loss against softmax labels, backward through pi only, Adam step;
- DPM sampling 256 x 16 actions x 15 model evaluations (energy + input gradient each).

Prints a Markdown table of median milliseconds. Usage: python3 torch_bench.py [--device cuda]
"""
import argparse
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


def sigma_alpha(t):
    log_alpha = -0.25 * t**2 * (20.0 - 0.1) - 0.5 * t * 0.1
    alpha = log_alpha.exp()
    return (1 - alpha**2).sqrt(), alpha


def median_ms(fn, device, warmup=3, reps=10):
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


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--device", default="cuda" if torch.cuda.is_available() else "cpu")
    device = torch.device(parser.parse_args().device)
    torch.manual_seed(0)
    model = Bdm().to(device)
    adam = torch.optim.Adam(model.parameters(), lr=3e-4)

    def train_step(batch=2048):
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

    mu = Bdm().to(device).eval()
    pi = Bdm().to(device).eval()
    pi.load_state_dict(mu.state_dict())
    for p in mu.parameters():
        p.requires_grad_(False)
    align_adam = torch.optim.Adam(pi.parameters(), lr=5e-5)

    def align_step(states=256, k=16, beta=1.0, alpha_e=3.0):
        s = torch.randn(states, 1, 17, device=device).expand(states, k, 17).reshape(-1, 17)
        a0 = torch.randn(states * k, 6, device=device).clamp(-1, 1)
        t = (torch.rand(states, 1, 1, device=device) * (1 - 1e-3) + 1e-3).expand(states, k, 1).reshape(-1, 1)
        sigma, alpha = sigma_alpha(t)
        at = alpha * a0 + sigma * torch.randn_like(a0)
        labels = torch.softmax(alpha_e * torch.randn(states, k, device=device), 1)
        logits = beta * (pi(at, s, t) - mu(at, s, t)).reshape(states, k)
        loss = -(labels * torch.log_softmax(logits, 1)).sum(1).mean()
        align_adam.zero_grad()
        loss.backward()
        align_adam.step()

    def sample(states=256, k=16, nfe=15):
        s = torch.randn(states * k, 17, device=device)
        x = torch.randn(states * k, 6, device=device)
        for i in range(nfe):
            t = torch.full((states * k, 1), 1.0 - i / nfe, device=device)
            x = x.detach().requires_grad_(True)
            (grad,) = torch.autograd.grad(mu(x, s, t).sum(), x)
            x = x + 0.01 * grad
        return x.detach()

    rows = [
        ("BDM train step, batch 2048", median_ms(train_step, device)),
        ("alignment step (M7), 256 states x K = 16", median_ms(align_step, device)),
        ("BDM sampling 256 states x 16 actions, 15 NFE", median_ms(sample, device, warmup=2, reps=5)),
    ]
    print(f"PyTorch {torch.__version__}, device {device}\n")
    print("| what | ms |\n|---|---:|")
    for name, ms in rows:
        print(f"| {name} | {ms:.2f} |")


if __name__ == "__main__":
    main()
