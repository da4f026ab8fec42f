"""High-level policies with one interface: at each 0.4 s decision, pick (alpha, dh).

``nominal`` (alpha 1, dh 0: the low-level controller alone, the paper's "Baseline"),
``conservative`` (a fixed slower command), ``look_only`` (a fixed command per look of the ground
under the base, ``eval.look_commands``: an idealised vision-only selector that classifies the
look perfectly and never sees the feel), ``random`` (a random library sequence),
``oracle`` (labels every candidate from the true simulator state and takes the cheapest:
the best any selector over this library can do, simulation only), ``robust_oracle`` (the
same from a few sensor-noise copies of the state, cheapest on average) and ``cart`` (a trained
CARTModule scoring the library from live observations; its exteroception can be masked).
Each returns the library index it chose, or -1 for a command outside the library.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import NamedTuple, Protocol

import numpy as np
import torch

from cart.data.rollout import Brancher
from cart.errors import ConfigError
from cart.modules.cart_module import CARTModule
from cart.modules.observation_batch import observation_batch
from cart.modules.selection import SelectionRule, select
from cart.sim.state_noise import StateNoise
from cart.tss import SequenceLibrary


class Situation(Protocol):
    """What a policy may consult at a decision: the robot's observation, and (the oracles and
    look_only, in simulation) the labeller that branches every candidate from the current state
    and the surface under the base. A data-collection or evaluation episode
    (``cart.data.collect.Episode``) is one."""

    brancher: Brancher

    def observe(self) -> dict:
        """RGB-D, height scan and proprioceptive window now (the keys the DataModule yields)."""
        ...

    def surface(self) -> tuple[str, str]:
        """(visual, physical) class of the ground under the base now, without rendering."""
        ...


class Policy(Protocol):
    """``last_scores`` / ``last_context``: what the last decision was made from, where the
    policy has it (per-candidate scores, higher is better; the context S_hat), for recording."""

    name: str
    last_scores: np.ndarray | None
    last_context: np.ndarray | None

    def choose(self, episode: Situation, rng: np.random.Generator, blind: bool) -> tuple[float, float, int]:
        """(alpha, dh, library index or -1) for the next decision."""
        ...


class FixedCommand:
    last_scores = last_context = None

    def __init__(self, name: str, alpha: float, dh: float) -> None:
        self.name, self.alpha, self.dh = name, alpha, dh

    def choose(self, episode: Situation, rng: np.random.Generator, blind: bool) -> tuple[float, float, int]:
        return self.alpha, self.dh, -1


class LookCommand:
    """A command per look (the visual class of the tile under the base, read from the simulator,
    so a perfect look classifier); looks not in ``commands`` get the nominal (1.0, 0.0). Nothing
    it reads depends on the feel, unlike a learned vision-only model whose camera rides the trunk."""

    name = "look_only"
    last_scores = last_context = None

    def __init__(self, commands: dict[str, tuple[float, float]]) -> None:
        self.commands = commands

    def choose(self, episode: Situation, rng: np.random.Generator, blind: bool) -> tuple[float, float, int]:
        alpha, dh = self.commands.get(episode.surface()[0], (1.0, 0.0))  # the look, read without a render
        return float(alpha), float(dh), -1


class RandomSequence:
    name = "random"
    last_scores = last_context = None

    def __init__(self, library: SequenceLibrary) -> None:
        self.library = library

    def choose(self, episode: Situation, rng: np.random.Generator, blind: bool) -> tuple[float, float, int]:
        k = int(rng.integers(self.library.size))
        alpha, dh = self.library.sequences[k, 0]
        return float(alpha), float(dh), k


class Oracle:
    """Its scores are minus each candidate's labelled cost."""

    name = "oracle"
    last_scores = last_context = None

    def __init__(self, library: SequenceLibrary) -> None:
        self.library = library

    def choose(self, episode: Situation, rng: np.random.Generator, blind: bool) -> tuple[float, float, int]:
        costs = episode.brancher.label(self.library).costs
        self.last_scores = -costs
        k = int(np.argmin(costs))
        alpha, dh = self.library.sequences[k, 0]
        return float(alpha), float(dh), k


class RobustOracle:
    """The oracle planning from ``copies`` copies of the state perturbed by sensor-level
    ``noise``, taking the candidate cheapest on average: what look-ahead is worth to a robot
    that knows its state only as well as its sensors do."""

    name = "robust_oracle"
    last_scores = last_context = None

    def __init__(self, library: SequenceLibrary, noise: StateNoise, copies: int) -> None:
        self.library, self.noise, self.copies = library, noise, copies

    def choose(self, episode: Situation, rng: np.random.Generator, blind: bool) -> tuple[float, float, int]:
        costs = episode.brancher.label(self.library, self.noise, self.copies, rng).costs
        self.last_scores = -costs
        k = int(np.argmin(costs))
        alpha, dh = self.library.sequences[k, 0]
        return float(alpha), float(dh), k


class Decision(NamedTuple):
    """What a CART decision saw: the observation and both contexts (normal and blind)."""

    observation: dict
    context: np.ndarray  # S_hat = [c_t; z_p]
    blind_context: np.ndarray  # [0; z_p]


class CartPolicy:
    """TSS with a trained model: score the library, apply the first command of the chosen
    sequence (the best score; with fall and gain heads, the lowest predicted expected cost,
    and the nominal unless the predicted gain exceeds the margin: cart.modules.selection).

    ``on_decision`` (studies) receives a :class:`Decision` each time. ``rule`` (a
    :class:`SelectionRule`; unset keys: the model's own) says how the predicted costs become a
    command. With ``hold`` the margin protects the command applied now (the constant candidate
    holding it) instead of the nominal. With ``fall_gate`` it leaves that command only where the
    model predicts it falls with a higher probability than the gate. With ``speedup_after`` = n > 1
    a command faster (higher alpha) than the one applied now is applied only once the model has
    chosen a faster one on n decisions in a row; slowing down is immediate. ``speedup_cost`` (J,
    models with the gain head) is added to the predicted cost of every candidate that starts faster
    than the command applied now. With ``max_alpha_step`` the same rule chooses among the candidates
    whose alpha is within that of the command applied now.
    """

    def __init__(self, model: CARTModule, name: str = "cart",
                 on_decision: Callable[[Decision], None] | None = None, rule: SelectionRule | None = None) -> None:
        self.model, self.name, self.on_decision = model.eval(), name, on_decision
        self.rule = (rule or SelectionRule()).for_model(model)  # unset keys: the model's own (stored with it)
        if self.rule.speedup_cost and not model.heads:
            raise ConfigError("eval.speedup_cost: the model has no gain head (model.loss.gain_weight=0), so it "
                              "predicts no cost to add the toll to; leave eval.speedup_cost unset")
        self.last_scores: np.ndarray | None = None
        self.last_context: np.ndarray | None = None
        self.last_outputs: dict[str, torch.Tensor] | None = None  # the model's per-candidate outputs it decided from
        self._episode: Situation | None = None
        self._current = model.nominal_index  # the constant candidate of the command applied now
        self._faster = 0  # decisions in a row on which the model chose a faster command than that

    def _start(self, episode: Situation) -> None:
        if episode is not self._episode:  # a new episode starts from the nominal command
            self._episode, self._current, self._faster = episode, self.model.nominal_index, 0

    def _kept(self) -> torch.Tensor | None:
        return torch.tensor([self._current], device=self.model.device) if self.rule.hold else None

    def _restricted(self, outputs: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        """``outputs`` with ``speedup_cost`` added to the predicted cost of each faster candidate and,
        under ``max_alpha_step``, every candidate out of reach priced out (a finite price: the rule
        subtracts its reference's cost, which may be out of reach too)."""
        first = self.model.sequences[:, 0, 0]
        now = first[self._current]
        extra = self.rule.speedup_cost * (first > now + 1e-6).float()
        if self.rule.max_alpha_step is not None:
            extra = extra + _OUT_OF_REACH * ((first - now).abs() > self.rule.max_alpha_step + 1e-6).float()
        out = dict(outputs)
        if "advantage" in out:
            out["advantage"] = out["advantage"] + extra.to(out["advantage"])
        out["score"] = out["score"] - extra.to(out["score"])  # a model without the heads ranks by score
        return out

    def _delayed(self, k: int) -> int:
        """``k``, or the command applied now while a faster one has been chosen on fewer than
        ``speedup_after`` decisions in a row."""
        if self.rule.speedup_after == 1:
            return k
        faster = float(self.model.sequences[k, 0, 0]) > float(self.model.sequences[self._current, 0, 0]) + 1e-6
        self._faster = self._faster + 1 if faster else 0
        if faster and self._faster < self.rule.speedup_after:
            return self._current
        self._faster = 0
        return k

    def follow(self, episode: Situation, k: int) -> None:
        """Library index ``k`` was applied in ``episode`` instead of this policy's choice (an
        aggregation round's exploration): the rule's state follows the command applied."""
        self._start(episode)
        if self.rule.tracks_command:
            alpha, dh = self.model.sequences[k, 0].tolist()
            self._current, self._faster = constant_candidate(self.model.sequences, alpha, dh), 0

    def choose(self, episode: Situation, rng: np.random.Generator, blind: bool) -> tuple[float, float, int]:
        self._start(episode)
        obs = episode.observe()
        batch = {k: v.to(self.model.device) for k, v in observation_batch(obs).items()}
        with torch.no_grad():
            context = self.model.context(batch, mask_exteroception=blind)
            outputs = self.model.predict(context)
            rule = self.rule
            priced = self._restricted(outputs) if rule.restricts else outputs
            chosen = select(priced, self.model.nominal_index, rule.margin, rule.fall_cost, self._kept(), rule.fall_gate)
            k = self._delayed(int(chosen[0]))
            self.last_outputs = outputs
            self.last_scores = outputs["score"][0].cpu().numpy()
            self.last_context = context[0].cpu().numpy()
            if self.on_decision is not None:
                other = self.model.context(batch, mask_exteroception=not blind)
                normal, masked = (other, context) if blind else (context, other)
                self.on_decision(Decision(obs, normal[0].cpu().numpy(), masked[0].cpu().numpy()))
        alpha, dh = self.model.sequences[k, 0].tolist()
        if self.rule.tracks_command:
            self._current = constant_candidate(self.model.sequences, alpha, dh)
        return float(alpha), float(dh), k


_OUT_OF_REACH = 1e6  # J: a candidate the alpha step limit rules out


def constant_candidate(sequences: torch.Tensor, alpha: float, dh: float) -> int:
    """The library index of the sequence holding (alpha, dh) throughout (the library holds one
    for every grid point, and every sequence starts on one)."""
    sequences = sequences.cpu()
    constant = (sequences == sequences[:, :1]).all(dim=-1).all(dim=-1)
    first = sequences[:, 0]
    match = constant & torch.isclose(first[:, 0], torch.tensor(alpha)) & torch.isclose(first[:, 1], torch.tensor(dh))
    hits = torch.nonzero(match).flatten()
    if hits.numel() == 0:
        raise ValueError(f"eval.hold: the library has no constant sequence ({alpha:g}, {dh:+g})")
    return int(hits[0])


MODEL_FREE = ("nominal", "conservative", "look_only", "random", "oracle", "robust_oracle")
MODEL_BASED = ("cart", "blind", "vision_only")


def selection_rule(eval_cfg) -> SelectionRule:
    """CART's selection rule as an ``eval`` config overrides it (unset keys: None, each model's own)."""
    return SelectionRule.from_mapping(eval_cfg)


def applied_rule(model: CARTModule, eval_cfg) -> SelectionRule:
    """The rule ``model`` runs under ``eval_cfg``: its overrides, else the model's own."""
    return selection_rule(eval_cfg).for_model(model)


LOOK_TABLE_REQUIRED = ("eval.look_commands: required by look_only, a command per look, e.g. "
                       "'eval.look_commands={grass:[0.8,0.0],ice:[0.6,0.0]}'")


def look_commands(eval_cfg, methods=()) -> dict[str, tuple[float, float]] | None:
    """``eval.look_commands`` ({look: [alpha, dh]}) as look_only takes it; None where unset
    (a clear error if look_only is among ``methods``)."""
    table = eval_cfg.get("look_commands")
    if not table:
        if "look_only" in methods:
            raise ConfigError(LOOK_TABLE_REQUIRED)
        return None
    if not isinstance(table, Mapping):
        raise ConfigError(f"eval.look_commands: {table!r} is not a mapping {{look: [alpha, dh]}}")
    out = {}
    for look, command in table.items():
        if not isinstance(command, Sequence) or isinstance(command, str) or len(command) != 2:
            raise ConfigError(f"eval.look_commands.{look}: {command} is not [alpha, dh]")
        out[str(look)] = (float(command[0]), float(command[1]))
    return out


def make_policy(name: str, library: SequenceLibrary, model: CARTModule | None = None,
                conservative_alpha: float = 0.6, noise: StateNoise | None = None, copies: int = 3,
                rule: SelectionRule | None = None, look_table: dict[str, tuple[float, float]] | None = None) -> Policy:
    if name == "nominal":
        return FixedCommand("nominal", 1.0, 0.0)
    if name == "conservative":
        return FixedCommand("conservative", conservative_alpha, 0.0)
    if name == "look_only":
        if not look_table:
            raise ConfigError(LOOK_TABLE_REQUIRED)
        return LookCommand(look_table)
    if name == "random":
        return RandomSequence(library)
    if name == "oracle":
        return Oracle(library)
    if name == "robust_oracle":
        return RobustOracle(library, noise if noise is not None else StateNoise(), copies)
    if name in MODEL_BASED:
        if model is None:
            raise ConfigError(f"eval.methods: {name!r} needs a trained model (ckpt=PATH)")
        return CartPolicy(model, name, rule=rule)
    allowed = ", ".join(MODEL_FREE + MODEL_BASED)
    raise ConfigError(f"eval.methods: unknown method {name!r}; allowed: {allowed}")
