"""The causal retargeting student ḡ_η (paper §3.5, Table 7) as a TensorDict module.

    s̄_t = ḡ_η(m^g_{t−k+1:t}, s̄_{t−ℓ:t−1}),   k = 24 source frames, ℓ = 2 previous outputs.

Network: a causal temporal convolution (kernel 3, 128 channels, GELU, dropout 0.1), a GRU (hidden 256)
over its outputs, and an MLP head on [GRU state | the ℓ previous outputs] that predicts the current
target frame (normalised target features: joint positions + root-motion features).

Two readings of "the last 24 frames + GRU" (``ModelConfig.recurrence``):

* ``"stream"`` (default): the GRU state is carried from frame to frame. One step is one conv output
  column (the newest ``kernel`` frames, the conv's receptive field), one GRU cell step and the head:
  O(1) per frame. Training warms the GRU up from zero over the ``k − 1`` frames before each rollout
  (truncated BPTT), and the stream's warm start runs the same warm-up on the still first frame, so the
  effective history at run time is everything since the last reset (through the GRU state).
* ``"window"``: the GRU restarts from zero on the last k frames every frame (k − 2 GRU steps per frame).
  Checkpoints written before ``recurrence`` existed load in this mode.

Because the convolution is valid, each conv output depends on ``kernel`` consecutive frames only, and the
whole-clip path (convolve the clip once, run the GRU once) is the same computation as stepping frame by
frame (tested to float tolerance).

Recurrent state, TorchRL style (like ``torchrl.modules.GRUModule``). The module reads ``source``
[B, C_s] and the state

* ``src_history`` [B, kernel − 1, C_s] (stream) or [B, k − 1, C_s] (window): the previous source frames;
* ``recurrent_state`` [B, 1, H] (stream only): the GRU state after the previous frame;
* ``prev_target`` [B, ℓ, C_t]: the student's previous outputs;
* ``is_init`` [B, 1] (optional): warm-start this row;

and writes ``target`` plus ``("next", key)`` for each state key; ``torchrl.envs.utils.step_mdp`` (or
:func:`advance`) moves them back.

Warm start (``is_init`` true, or no state in the input): the source stood still before the first frame
(the history is the first frame repeated; in stream mode the GRU state is the zero state run over the
k − kernel conv outputs of that still history), and the previous outputs are the student's own
prediction on the still history, iterated ℓ times from the training mean (0 in normalised units).

Recurrent mode (``module.set_recurrent_mode(True)``): the input TensorDict is [B, T] (whole clips),
the state is read at t = 0, and every output has the time dimension; ``is_init`` is honoured at t = 0.
"""

from __future__ import annotations

import copy

import torch
import torch.nn.functional as F
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torch import nn

from xmorph.causal.config import ModelConfig

SOURCE, TARGET, HISTORY, PREV, IS_INIT = "source", "target", "src_history", "prev_target", "is_init"
RECURRENT = "recurrent_state"


class CausalStudentNet(nn.Module):
    """causal conv(k=3) → GRU → MLP head on [GRU state | previous outputs]."""

    def __init__(self, source_dim: int, target_dim: int, cfg: ModelConfig | None = None):
        super().__init__()
        cfg = cfg or ModelConfig()
        self.cfg, self.source_dim, self.target_dim = cfg, source_dim, target_dim
        self.history, self.prev_outputs, self.kernel = cfg.history, cfg.prev_outputs, cfg.conv_kernel
        self.stateful = cfg.recurrence == "stream"
        self.conv = nn.Conv1d(source_dim, cfg.conv_channels, cfg.conv_kernel)
        self.act = nn.GELU()
        self.drop = nn.Dropout(cfg.dropout)
        self.gru = nn.GRU(cfg.conv_channels, cfg.gru_hidden, batch_first=True)
        self.head = nn.Sequential(nn.Linear(cfg.gru_hidden + cfg.prev_outputs * target_dim, cfg.head_hidden), nn.GELU(),
                                  nn.Linear(cfg.head_hidden, target_dim))

    @property
    def window(self) -> int:
        """GRU steps per k-frame window (conv outputs of k frames)."""
        return self.history - self.kernel + 1

    @property
    def context(self) -> int:
        """Source frames kept in the state besides the current one: kernel − 1 (stream) or k − 1 (window)."""
        return self.kernel - 1 if self.stateful else self.history - 1

    def _conv(self, frames: torch.Tensor) -> torch.Tensor:
        """[N, L, C_s] → [N, L − kernel + 1, conv_channels]."""
        return self.drop(self.act(self.conv(frames.transpose(1, 2)))).transpose(1, 2)

    def encode(self, windows: torch.Tensor) -> torch.Tensor:
        """Source windows [N, k, C_s] → GRU state after the window, started from zero [N, hidden]."""
        _, h = self.gru(self._conv(windows))
        return h[-1]

    def encode_sequence(self, frames: torch.Tensor, h0: torch.Tensor | None = None) -> torch.Tensor:
        """GRU states [B, T', hidden] for padded source ``frames`` [B, L, C_s].

        Stream: one state per conv output (T' = L − kernel + 1), the GRU started from ``h0`` [B, hidden]
        (zero if ``None``). Window: the states of the windows ending at each frame from k − 1 on
        (T' = L − k + 1), each started from zero.
        """
        b = frames.shape[0]
        conv = self._conv(frames)
        if self.stateful:
            out, _ = self.gru(conv, None if h0 is None else h0.unsqueeze(0).contiguous())
            return out
        win = conv.unfold(1, self.window, 1).permute(0, 1, 3, 2)  # [B, T, window, C]
        t = win.shape[1]
        _, h = self.gru(win.reshape(b * t, self.window, conv.shape[-1]))
        return h[-1].reshape(b, t, -1)

    def _conv_matrix(self) -> torch.Tensor:
        """The conv weight as a matrix [C, kernel · C_s] on time-major flattened frames (cached without grad)."""
        w = self.conv.weight
        if torch.is_grad_enabled() and w.requires_grad:
            return w.permute(0, 2, 1).reshape(w.shape[0], -1)
        key = (w.data_ptr(), w._version)
        if getattr(self, "_conv_key", None) != key:
            with torch.no_grad():
                self._conv_mat = w.permute(0, 2, 1).reshape(w.shape[0], -1).clone()
            self._conv_key = key
        return self._conv_mat

    def cell(self, frames: torch.Tensor, h: torch.Tensor | None) -> torch.Tensor:
        """One frame: ``frames`` [B, context + 1, C_s] (oldest first), state [B, H] → the new GRU state [B, H].

        Stream: one conv column on the newest ``kernel`` frames (a matrix product) and one GRU cell step.
        Window: the whole window from zero (``h`` is ignored).
        """
        if not self.stateful:
            return self.encode(frames)
        col = F.gelu(F.linear(frames[:, -self.kernel:].flatten(1), self._conv_matrix(), self.conv.bias))
        if self.training:
            col = self.drop(col)
        g = self.gru
        return torch.gru_cell(col, h, g.weight_ih_l0, g.weight_hh_l0, g.bias_ih_l0, g.bias_hh_l0)

    def step(self, frames: torch.Tensor, h: torch.Tensor | None, prev: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """One streaming step: (frames [B, context + 1, C_s], state [B, H], prev [B, ℓ, C_t]) → (y [B, C_t], state)."""
        h = self.cell(frames, h)
        first, _, last = self.head
        z = torch.cat([h, prev.flatten(1)], dim=-1)
        return F.linear(F.gelu(F.linear(z, first.weight, first.bias)), last.weight, last.bias), h

    def decode(self, hidden: torch.Tensor, prev: torch.Tensor) -> torch.Tensor:
        """GRU state [..., hidden] and previous outputs [..., ℓ, C_t] → current target frame [..., C_t]."""
        return self.head(torch.cat([hidden, prev.flatten(-2)], dim=-1))

    def warm_prev(self, hidden: torch.Tensor) -> torch.Tensor:
        """The warm-start context: the student's own output on ``hidden``, iterated ℓ times from 0."""
        prev = hidden.new_zeros(*hidden.shape[:-1], self.prev_outputs, self.target_dim)
        for _ in range(self.prev_outputs):
            prev = torch.cat([prev[..., 1:, :], self.decode(hidden, prev).unsqueeze(-2)], dim=-2)
        return prev

    def initial_state(self, source: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor]:
        """Warm-start state (history [B, context, C_s], GRU state [B, H] or None, prev [B, ℓ, C_t]) for ``source`` [B, C_s]."""
        b, c = source.shape
        still = source.unsqueeze(1).expand(b, self.history, c)
        if not self.stateful:
            return still[:, 1:], None, self.warm_prev(self.encode(still))
        hidden = self.encode_sequence(still)                 # [B, window, H]; the last one includes this frame
        h0 = hidden[:, -2] if hidden.shape[1] > 1 else hidden.new_zeros(b, hidden.shape[-1])
        return still[:, :self.kernel - 1], h0, self.warm_prev(hidden[:, -1])


class StreamStep:
    """:meth:`CausalStudentNet.step` of a stream-mode net in eval mode on plain tensors (the runtime's fast path).

    Holds references to the net's parameters (in-place updates such as ``load_state_dict`` are seen) and
    skips the ``nn.Module`` dispatch; ``frames`` must be the newest ``kernel`` frames [B, kernel, C_s].
    """

    def __init__(self, net: CausalStudentNet):
        if not net.stateful:
            raise ValueError("StreamStep needs a stream-mode net (recurrence: stream)")
        first, _, last = net.head
        g = net.gru
        self.net, self.conv_bias = net, net.conv.bias
        self.gru = (g.weight_ih_l0, g.weight_hh_l0, g.bias_ih_l0, g.bias_hh_l0)
        self.w1, self.b1, self.w2, self.b2 = first.weight, first.bias, last.weight, last.bias

    def __call__(self, frames: torch.Tensor, h: torch.Tensor, prev: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        col = F.gelu(F.linear(frames.flatten(1), self.net._conv_matrix(), self.conv_bias))
        h = torch.gru_cell(col, h, *self.gru)
        z = F.gelu(F.linear(torch.cat([h, prev.flatten(1)], dim=1), self.w1, self.b1))
        return F.linear(z, self.w2, self.b2), h


class CausalStudent(TensorDictModuleBase):
    """ḡ_η as a TensorDict module; see the module docstring for keys, state and warm start."""

    def __init__(self, net: CausalStudentNet, recurrent_mode: bool = False):
        super().__init__()
        self.net = net
        self.recurrent_mode = recurrent_mode
        self.state_keys = [HISTORY, RECURRENT, PREV] if net.stateful else [HISTORY, PREV]
        self.in_keys = [SOURCE, *self.state_keys, IS_INIT]
        self.out_keys = [TARGET, *(("next", k) for k in self.state_keys)]

    def set_recurrent_mode(self, mode: bool = True) -> "CausalStudent":
        """A copy sharing the parameters, in (or out of) whole-clip mode (TorchRL's convention)."""
        out = copy.copy(self)
        out.recurrent_mode = mode
        return out

    def initial_state(self, source: torch.Tensor):
        """Warm-start state (history, GRU state or None, previous outputs) for a first frame ``source`` [B, C_s]."""
        return self.net.initial_state(source)

    def _state(self, td: TensorDictBase, source: torch.Tensor):
        """History, GRU state and previous outputs for the (first) frame ``source`` [B, C_s], warm-started where needed."""
        keys = td.keys()
        if any(k not in keys for k in self.state_keys):
            return self.initial_state(source)
        state = [td[k][:, 0] if self.recurrent_mode else td[k] for k in self.state_keys]
        if self.net.stateful:
            state[1] = state[1][:, -1]                       # [B, 1, H] → [B, H]
        else:
            state.insert(1, None)
        init = td.get(IS_INIT, None)
        if init is not None:
            init = init[:, 0] if self.recurrent_mode else init
            init = init.reshape(source.shape[0]).bool()
            if init.any():
                fresh = self.initial_state(source)
                state = [s if s is None else torch.where(init.reshape(-1, *[1] * (s.ndim - 1)), f, s)
                         for s, f in zip(state, fresh)]
        return state

    def _write_state(self, td: TensorDictBase, history, hidden, prev) -> None:
        td.set(("next", HISTORY), history)
        if self.net.stateful:
            td.set(("next", RECURRENT), hidden.unsqueeze(-2))
        td.set(("next", PREV), prev)

    def forward(self, td: TensorDictBase) -> TensorDictBase:
        source, net = td[SOURCE], self.net
        if not self.recurrent_mode:
            history, h, prev = self._state(td, source)
            frames = torch.cat([history, source.unsqueeze(-2)], dim=-2)
            y, h = net.step(frames, h, prev)
            td.set(TARGET, y)
            self._write_state(td, frames[:, 1:], h, torch.cat([prev[:, 1:], y.unsqueeze(1)], dim=1))
            return td
        history, h, prev = self._state(td, source[:, 0])
        frames = torch.cat([history, source], dim=1)          # [B, context + T, C_s]
        hidden = net.encode_sequence(frames, h)               # [B, T, H]
        outs, prevs = [], []
        for t in range(source.shape[1]):
            y = net.decode(hidden[:, t], prev)
            prev = torch.cat([prev[:, 1:], y.unsqueeze(1)], dim=1)
            outs.append(y)
            prevs.append(prev)
        td.set(TARGET, torch.stack(outs, dim=1))
        self._write_state(td, frames.unfold(1, net.context, 1)[:, 1:].permute(0, 1, 3, 2), hidden,
                          torch.stack(prevs, dim=1))
        return td


def advance(td: TensorDictBase) -> TensorDict:
    """The state part of the next step's input: ``("next", key)`` → ``key`` (``step_mdp`` for the state only)."""
    keys = [k for k in (HISTORY, RECURRENT, PREV) if ("next", k) in td.keys(include_nested=True)]
    return TensorDict({k: td["next", k] for k in keys}, batch_size=td.batch_size)


def build_student(source_dim: int, target_dim: int, cfg: ModelConfig | None = None) -> CausalStudent:
    return CausalStudent(CausalStudentNet(source_dim, target_dim, cfg))


def num_parameters(module: nn.Module) -> int:
    return sum(p.numel() for p in module.parameters())
