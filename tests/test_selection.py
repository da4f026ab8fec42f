"""Fall-aware selection, the do-no-harm margin, robust standardisation: known answers."""

from __future__ import annotations

import torch
from conftest import FirstToken, ScriptedModel

from cart.modules.cart_module import CARTModule
from cart.modules.losses import robust_standardise, standardise
from cart.modules.mesh import MeshEncoder
from cart.modules.ranking import selection_metrics
from cart.modules.scorer import Scorer
from cart.modules.selection import SelectionRule, select
from cart.modules.sequence import SequenceEncoder


def _outputs(advantage, fall_prob):
    a = torch.tensor([advantage], dtype=torch.float32)
    p = torch.tensor([fall_prob], dtype=torch.float32).clamp(1e-6, 1 - 1e-6)
    return {"score": -a, "advantage": a, "fall_logit": torch.log(p / (1 - p))}


def test_margin_keeps_nominal_unless_the_predicted_gain_exceeds_it():
    out = _outputs([0.0, -0.01, 0.02], [0.1, 0.1, 0.1])  # candidate 1 promises 0.01 J less
    assert int(select(out, nominal=0, margin=0.02, fall_cost=5.0)) == 0
    assert int(select(out, nominal=0, margin=0.005, fall_cost=5.0)) == 1
    assert int(select(out, nominal=0, margin=0.0, fall_cost=5.0)) == 1


def test_predicted_fall_risk_outweighs_a_small_gain():
    # candidate 1: 0.1 J cheaper if it stands, but falls half the time (a fall costs 5 J)
    out = _outputs([0.0, -0.1, 0.05], [0.0, 0.5, 0.0])
    assert int(select(out, nominal=0, fall_cost=5.0)) == 0
    assert int(select(out, nominal=0, fall_cost=0.0)) == 1
    # and where the nominal is the risky one, leaving it is a gain
    out = _outputs([0.0, 0.05, 0.2], [0.6, 0.0, 0.0])
    assert int(select(out, nominal=0, margin=0.5, fall_cost=5.0)) == 1  # 3 J - 0.05 J > margin


def test_the_fall_gate_leaves_nominal_only_where_nominal_is_predicted_to_fall():
    safe = _outputs([0.0, -0.2, 0.0], [0.1, 0.0, 0.0])  # a large cost gain, nominal safe enough
    assert int(select(safe, nominal=0, fall_cost=5.0)) == 1
    assert int(select(safe, nominal=0, fall_cost=5.0, gate=0.3)) == 0
    risky = _outputs([0.0, 0.05, 0.0], [0.4, 0.0, 0.3])  # nominal predicted to fall 40 % of the time
    assert int(select(risky, nominal=0, fall_cost=5.0, gate=0.3)) == 1
    assert int(select(risky, nominal=0, fall_cost=5.0, gate=0.5)) == 0
    assert int(select(risky, nominal=0, margin=2.0, fall_cost=5.0, gate=0.3)) == 0  # 1.95 J: margin applies
    # with hold the gate reads the held candidate's risk
    assert int(select(risky, nominal=0, fall_cost=5.0, keep=torch.tensor([2]), gate=0.35)) == 2
    assert int(select(risky, nominal=0, fall_cost=5.0, keep=torch.tensor([2]), gate=0.25)) == 1


def test_without_heads_the_best_score_is_chosen():
    assert int(select({"score": torch.tensor([[0.1, 0.9, 0.3]])}, nominal=0, margin=10.0)) == 1


def test_robust_standardisation_is_not_flattened_by_a_fall():
    costs = torch.tensor([[1.0, 2.0, 3.0, 8.0]])
    fell = torch.tensor([[False, False, False, True]])
    z = robust_standardise(costs, fell)
    assert torch.allclose(z, torch.tensor([[-1.0, 0.0, 1.0, 3.0]]))  # survivors: mean 2, std 1; the fall 2 behind
    plain = standardise(costs)
    assert (plain[0, 2] - plain[0, 0]) < 0.7 < (z[0, 2] - z[0, 0])  # plain: the fall's std shrinks a 2 J spread
    # fewer than two survivors: every candidate counts, as in plain standardisation
    assert torch.allclose(robust_standardise(costs, torch.tensor([[False, True, True, True]])), plain, atol=1e-5)


def test_fall_metrics_by_hand():
    costs = torch.tensor([[0.5, 5.2, 0.4], [5.1, 5.3, 5.2], [0.3, 0.2, 5.5]])
    fell = torch.tensor([[False, True, False], [True, True, True], [False, False, True]])
    chosen = torch.tensor([1, 0, 2])
    m = selection_metrics(-costs, costs, nominal=0, fell=fell, chosen=chosen)
    assert m["fall_regret"].tolist() == [1.0, 0.0, 1.0]  # sample 1: every candidate falls, no regret
    assert m["choice_falls"].tolist() == [1.0, 1.0, 1.0] and m["nominal_falls"].tolist() == [0.0, 1.0, 0.0]
    assert torch.allclose(m["regret"], torch.tensor([4.8, 0.0, 5.3]))


def test_fall_head_learns_a_separable_case():
    # Candidates with alpha > 1 fall exactly where the first height-scan value is positive.
    seqs = torch.tensor([[[a, 0.0]] for a in (0.6, 1.0, 1.2, 1.4)])
    gen = torch.Generator().manual_seed(0)
    model = CARTModule(seqs, nominal_index=1, mesh=MeshEncoder(in_dim=8, hidden=32, out_dim=16),
                       fusion=lambda in_dims: FirstToken(in_dims[0]),
                       sequence_encoder=lambda seq_len: SequenceEncoder(seq_len, hidden=16, out_dim=8),
                       scorer=lambda **kw: Scorer(hidden=64, **kw), loss={"fall_weight": 1.0, "gain_weight": 1.0},
                       ext_dropout=0.0)
    opt = torch.optim.Adam(model.parameters(), lr=3e-3)

    def batch(n):
        scan = torch.randn(n, 8, generator=gen)
        fell = (scan[:, :1] > 0) & (seqs[:, 0, 0] > 1.0)[None]
        costs = 0.1 * (seqs[:, 0, 0] - 1.0).abs()[None].expand(n, -1) + 5.0 * fell
        return {"height_scan": scan, "costs": costs, "fell": fell}

    model.train()
    for _ in range(300):
        b = batch(64)
        loss = model._loss(model.predict(model.context(b)), b)
        opt.zero_grad()
        loss.backward()
        opt.step()
    model.eval()
    b = batch(512)
    with torch.no_grad():
        out = model.predict(model.context(b))
        accuracy = ((out["fall_logit"] > 0) == b["fell"]).float().mean()
        chosen = model.decide(model.context(b), margin=0.0)
    assert accuracy > 0.95
    assert not b["fell"].gather(1, chosen[:, None]).any()  # it never picks a candidate that falls



def test_hold_makes_the_current_command_the_reference():
    # candidate 2 is held now; candidate 1 promises 0.03 J less than the nominal, 0.01 less than holding
    out = _outputs([0.0, -0.03, -0.02], [0.1, 0.1, 0.1])
    assert int(select(out, nominal=0, margin=0.02, fall_cost=5.0)) == 1  # against nominal: 0.03 > 0.02
    assert int(select(out, nominal=0, margin=0.02, fall_cost=5.0, keep=torch.tensor([2]))) == 2  # 0.01 < 0.02
    assert int(select(out, nominal=0, margin=0.005, fall_cost=5.0, keep=torch.tensor([2]))) == 1
    # the held candidate is kept even where the nominal would be better, unless that gain clears the margin
    out = _outputs([0.0, 0.01, 0.015], [0.1, 0.1, 0.1])
    assert int(select(out, nominal=0, margin=0.02, fall_cost=5.0, keep=torch.tensor([2]))) == 2
    assert int(select(out, nominal=0, margin=0.01, fall_cost=5.0, keep=torch.tensor([2]))) == 0


def test_a_cart_policy_with_hold_keeps_its_command_across_decisions():
    import numpy as np
    from omegaconf import OmegaConf

    from cart.config.schema import TssConfig
    from cart.eval.policies import CartPolicy, constant_candidate
    from cart.tss import build_library

    library = build_library(OmegaConf.to_object(OmegaConf.structured(TssConfig)))
    seqs = torch.from_numpy(library.sequences)
    k = constant_candidate(seqs, 0.8, 0.04)
    assert (seqs[k] == torch.tensor([0.8, 0.04])).all()
    ramps = [i for i in range(len(seqs)) if not (seqs[i] == seqs[i, :1]).all()]
    assert ramps and k not in ramps  # a ramp that starts at (0.8, 0.04) is not the held command

    class Scripted(ScriptedModel):
        """Predicts candidate ``best`` 0.03 J better than nominal and its constant 0.02 J better."""
        def __init__(self, best: int, held: int) -> None:
            super().__init__(seqs, library.nominal_index, margin=0.015)
            self.best, self.held = best, held

        def predict(self, context):
            a = torch.zeros(1, len(seqs))
            a[0, self.best], a[0, self.held] = -0.03, -0.02
            return {"score": -a, "advantage": a, "fall_logit": torch.full_like(a, -5.0)}

    class Episode:
        def observe(self):
            return {}

    import cart.eval.policies as policies
    best = next(i for i in range(len(seqs)) if i != k and i not in ramps and i != library.nominal_index)
    model = Scripted(best, k)
    original = policies.observation_batch
    policies.observation_batch = lambda obs: {}
    try:
        episode, rng = Episode(), np.random.default_rng(0)
        held = CartPolicy(model, rule=SelectionRule(hold=True))
        model.best, model.held = k, best  # first decision: the constant k is 0.03 better than nominal
        assert held.choose(episode, rng, False)[2] == k
        model.best, model.held = best, k  # then another is 0.01 better than holding k: below the margin
        assert held.choose(episode, rng, False)[2] == k
        assert CartPolicy(model).choose(episode, rng, False)[2] == best  # against nominal it would switch
        assert held.choose(Episode(), rng, False)[2] == best  # a new episode starts from nominal again
        model.hold = True  # a model whose margin was chosen under hold runs hold unless told otherwise
        assert CartPolicy(model).rule.hold and not CartPolicy(model, rule=SelectionRule(hold=False)).rule.hold
        model.hold = False
        assert CartPolicy(model, rule=SelectionRule(hold=True)).rule.hold and not CartPolicy(model).rule.hold
    finally:
        policies.observation_batch = original
