"""Fall-aware selection, the do-no-harm margin, robust standardisation: known answers."""

from __future__ import annotations

import torch

from cart.modules.cart_module import CARTModule
from cart.modules.losses import robust_standardise, standardise
from cart.modules.mesh import MeshEncoder
from cart.modules.ranking import selection_metrics
from cart.modules.scorer import Scorer
from cart.modules.selection import select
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
                       fusion=lambda in_dims: _Identity(in_dims[0]),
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


class _Identity(torch.nn.Module):
    def __init__(self, dim: int) -> None:
        super().__init__()
        self.out_dim = dim

    def forward(self, tokens: list[torch.Tensor]) -> torch.Tensor:
        return tokens[0]
