"""The causal retargeting student ḡ_η (paper §3.5, Table 7) as a TensorDict module.

    s̄_t = ḡ_η(m^g_{t−k+1:t}, s̄_{t−ℓ:t−1}),   k = 24 source frames, ℓ = 2 previous outputs.

Network: a *valid* temporal convolution (kernel 3, 128 channels, GELU, dropout 0.1) over the k source
frames, a GRU (hidden 256) over the k−2 conv outputs (started from zero for every window), and an
MLP head on [last GRU state | the ℓ previous outputs] that predicts the current target frame
(normalised target features: joint positions + root-motion features).

Because the convolution is valid, each conv output depends on 3 consecutive source frames only; the
whole-clip path convolves the clip once and gathers the windows, which is the same computation as
stepping frame by frame (tested to float tolerance).

Recurrent state, TorchRL style (like ``torchrl.modules.GRUModule``): the module reads
``src_history`` [B, k−1, C_s] (the previous k−1 normalised source frames), ``prev_target`` [B, ℓ, C_t]
and ``is_init`` [B, 1], and writes ``target`` plus ``("next", "src_history")`` and
``("next", "prev_target")``; ``torchrl.envs.utils.step_mdp`` (or :func:`advance`) moves them back.

Warm start (``is_init`` true, or no state in the input): the history is the current frame repeated
k−1 times (the source stood still before the first frame) and the previous outputs are the student's
own prediction on that still history, iterated ℓ times from the training mean (0 in normalised units).

Recurrent mode (``module.set_recurrent_mode(True)``): the input TensorDict is [B, T] (whole clips),
the state is read at t = 0, and every output has the time dimension; ``is_init`` is honoured at t = 0.
"""

from __future__ import annotations

import copy

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torch import nn

from xmorph.causal.config import ModelConfig

SOURCE, TARGET, HISTORY, PREV, IS_INIT = "source", "target", "src_history", "prev_target", "is_init"


class CausalStudentNet(nn.Module):
    """conv(k=3, valid) → GRU → MLP head on [GRU state | previous outputs]."""

    def __init__(self, source_dim: int, target_dim: int, cfg: ModelConfig | None = None):
        super().__init__()
        cfg = cfg or ModelConfig()
        self.cfg, self.source_dim, self.target_dim = cfg, source_dim, target_dim
        self.history, self.prev_outputs, self.kernel = cfg.history, cfg.prev_outputs, cfg.conv_kernel
        self.conv = nn.Conv1d(source_dim, cfg.conv_channels, cfg.conv_kernel)
        self.act = nn.GELU()
        self.drop = nn.Dropout(cfg.dropout)
        self.gru = nn.GRU(cfg.conv_channels, cfg.gru_hidden, batch_first=True)
        self.head = nn.Sequential(nn.Linear(cfg.gru_hidden + cfg.prev_outputs * target_dim, cfg.head_hidden), nn.GELU(),
                                  nn.Linear(cfg.head_hidden, target_dim))

    @property
    def window(self) -> int:
        """GRU steps per window (conv outputs of k frames)."""
        return self.history - self.kernel + 1

    def _conv(self, frames: torch.Tensor) -> torch.Tensor:
        """[N, L, C_s] → [N, L − kernel + 1, conv_channels]."""
        return self.drop(self.act(self.conv(frames.transpose(1, 2)))).transpose(1, 2)

    def encode(self, windows: torch.Tensor) -> torch.Tensor:
        """Source windows [N, k, C_s] → GRU state after the window [N, hidden]."""
        _, h = self.gru(self._conv(windows))
        return h[-1]

    def encode_sequence(self, frames: torch.Tensor) -> torch.Tensor:
        """Padded source [B, k − 1 + T, C_s] → the states of the T windows ending at each frame [B, T, hidden]."""
        b = frames.shape[0]
        conv = self._conv(frames)                                  # [B, T + window − 1, C]
        win = conv.unfold(1, self.window, 1).permute(0, 1, 3, 2)  # [B, T, window, C]
        t = win.shape[1]
        _, h = self.gru(win.reshape(b * t, self.window, conv.shape[-1]))
        return h[-1].reshape(b, t, -1)

    def decode(self, hidden: torch.Tensor, prev: torch.Tensor) -> torch.Tensor:
        """GRU state [..., hidden] and previous outputs [..., ℓ, C_t] → current target frame [..., C_t]."""
        return self.head(torch.cat([hidden, prev.flatten(-2)], dim=-1))

    def warm_prev(self, hidden: torch.Tensor) -> torch.Tensor:
        """The warm-start context: the student's own output on ``hidden``, iterated ℓ times from 0."""
        prev = hidden.new_zeros(*hidden.shape[:-1], self.prev_outputs, self.target_dim)
        for _ in range(self.prev_outputs):
            prev = torch.cat([prev[..., 1:, :], self.decode(hidden, prev).unsqueeze(-2)], dim=-2)
        return prev


class CausalStudent(TensorDictModuleBase):
    """ḡ_η as a TensorDict module; see the module docstring for keys, state and warm start."""

    in_keys = [SOURCE, HISTORY, PREV, IS_INIT]
    out_keys = [TARGET, ("next", HISTORY), ("next", PREV)]

    def __init__(self, net: CausalStudentNet, recurrent_mode: bool = False):
        super().__init__()
        self.net = net
        self.recurrent_mode = recurrent_mode

    def set_recurrent_mode(self, mode: bool = True) -> "CausalStudent":
        """A copy sharing the parameters, in (or out of) whole-clip mode (TorchRL's convention)."""
        out = copy.copy(self)
        out.recurrent_mode = mode
        return out

    def initial_state(self, source: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Warm-start state (history, previous outputs) for a first frame ``source`` [B, C_s]."""
        history = source.unsqueeze(-2).expand(*source.shape[:-1], self.net.history - 1, source.shape[-1])
        hidden = self.net.encode(torch.cat([history, source.unsqueeze(-2)], dim=-2))
        return history, self.net.warm_prev(hidden)

    def _state(self, td: TensorDictBase, source: torch.Tensor):
        """History and previous outputs for the (first) frame ``source`` [B, C_s], warm-started where needed."""
        if HISTORY not in td.keys() or PREV not in td.keys():
            return self.initial_state(source)
        history, prev = td[HISTORY], td[PREV]
        if self.recurrent_mode:
            history, prev = history[:, 0], prev[:, 0]
        init = td.get(IS_INIT, None)
        if init is not None:
            init = init[:, 0] if self.recurrent_mode else init
            init = init.reshape(source.shape[0]).bool()
            if init.any():
                h0, p0 = self.initial_state(source)
                history = torch.where(init[:, None, None], h0, history)
                prev = torch.where(init[:, None, None], p0, prev)
        return history, prev

    def forward(self, td: TensorDictBase) -> TensorDictBase:
        source = td[SOURCE]
        if not self.recurrent_mode:
            history, prev = self._state(td, source)
            frames = torch.cat([history, source.unsqueeze(-2)], dim=-2)
            y = self.net.decode(self.net.encode(frames), prev)
            td.set(TARGET, y)
            td.set(("next", HISTORY), frames[:, 1:])
            td.set(("next", PREV), torch.cat([prev[:, 1:], y.unsqueeze(1)], dim=1))
            return td
        history, prev = self._state(td, source[:, 0])
        frames = torch.cat([history, source], dim=1)          # [B, k − 1 + T, C_s]
        hidden = self.net.encode_sequence(frames)             # [B, T, H]
        outs, prevs = [], []
        for t in range(source.shape[1]):
            y = self.net.decode(hidden[:, t], prev)
            prev = torch.cat([prev[:, 1:], y.unsqueeze(1)], dim=1)
            outs.append(y)
            prevs.append(prev)
        k = self.net.history
        td.set(TARGET, torch.stack(outs, dim=1))
        td.set(("next", HISTORY), frames.unfold(1, k - 1, 1)[:, 1:].permute(0, 1, 3, 2))
        td.set(("next", PREV), torch.stack(prevs, dim=1))
        return td


def advance(td: TensorDictBase) -> TensorDict:
    """The state part of the next step's input: ``("next", key)`` → ``key`` (``step_mdp`` for the state only)."""
    return TensorDict({HISTORY: td["next", HISTORY], PREV: td["next", PREV]}, batch_size=td.batch_size)


def build_student(source_dim: int, target_dim: int, cfg: ModelConfig | None = None) -> CausalStudent:
    return CausalStudent(CausalStudentNet(source_dim, target_dim, cfg))


def num_parameters(module: nn.Module) -> int:
    return sum(p.numel() for p in module.parameters())
