"""The four networks, their shapes and the loss functions."""

from __future__ import annotations

import torch

from gesto.generative.model import (
    ModelConfig,
    Networks,
    StyleCritic,
    blend,
    draw_noise,
    noise_from_latent,
)
from gesto.generative.train import (
    adversarial_loss,
    autoencoder_loss,
    discriminator_loss,
    paired_l2,
    style_loss,
)

CONFIG = ModelConfig(max_len=12, hidden=8, embedding=4, noise=3, label=2, generator_hidden=12)


def test_shapes():
    nets = Networks.build(CONFIG, seed=0)
    x = torch.rand(5, 12, 2)
    h = nets.encoder(x)
    assert h.shape == (5, 12, 4) and bool(((h > 0) & (h < 1)).all())
    speed, active = nets.decoder(h)
    assert speed.shape == active.shape == (5, 12) and bool((speed >= 0).all())
    z = draw_noise(5, CONFIG, torch.Generator().manual_seed(0))
    assert z.shape == (5, 12, 3)
    fake = nets.generator(z, torch.tensor([0.0, 1.0, 0.5, 0.25, 1.0]))
    assert fake.shape == (5, 12, 4)
    assert nets.discriminator(fake, torch.zeros(5)).shape == (5,)


def test_noise_series_is_uniform_with_a_shared_part():
    config = ModelConfig(max_len=50, noise=8, noise_correlation=0.5)
    z = draw_noise(4000, config, torch.Generator().manual_seed(1))  # (4000, 50, 8)
    assert float(z.min()) >= 0.0 and float(z.max()) < 1.0
    assert abs(float(z.mean()) - 0.5) < 0.01
    # rho u + (1 - rho) e with rho = 1/2: steps correlate by rho^2 / (rho^2 + (1 - rho)^2)
    correlation = torch.corrcoef(torch.stack([z[:, 3, 0], z[:, 40, 0]]))[0, 1]
    assert abs(float(correlation) - 0.5) < 0.05


def test_blend_interpolates_the_two_label_embeddings():
    table = torch.tensor([[1.0, 2.0], [3.0, 6.0]])
    out = blend(table, torch.tensor([0.0, 1.0, 0.25]))
    torch.testing.assert_close(out, torch.tensor([[1.0, 2.0], [3.0, 6.0], [1.5, 3.0]]))


def test_build_is_seeded():
    a, b, c = (Networks.build(CONFIG, seed=s) for s in (3, 3, 4))
    for name in Networks.names():
        pa, pb, pc = (dict(getattr(n, name).named_parameters()) for n in (a, b, c))
        assert all(torch.equal(pa[k], pb[k]) for k in pa)
        assert any(not torch.equal(pa[k], pc[k]) for k in pa)


def test_generator_output_depends_on_carefulness():
    nets = Networks.build(CONFIG, seed=0)
    with torch.no_grad():
        nets.generator.labels.copy_(torch.tensor([[1.0, -1.0, 0.5], [0.2, 2.0, -1.0]]))
    z = draw_noise(2, CONFIG, torch.Generator().manual_seed(0))
    z = z[:1].expand(2, -1, -1)
    out = nets.generator(z, torch.tensor([0.0, 1.0]))
    assert not torch.allclose(out[0], out[1])


def test_noise_from_latent_holds_the_latent_and_draw_noise_uses_it():
    config = ModelConfig(max_len=6, noise=3, noise_correlation=1.0)
    latent = torch.tensor([[0.0, 1.0, -1.0]])
    noise = noise_from_latent(latent, config, torch.Generator().manual_seed(0))
    torch.testing.assert_close(noise[0], torch.special.ndtr(latent)[0].expand(6, 3))
    a = draw_noise(2, config, torch.Generator().manual_seed(4))
    b = noise_from_latent(
        torch.randn(2, 3, generator=torch.Generator().manual_seed(4)), config, torch.Generator()
    )
    torch.testing.assert_close(a, b)


def test_paired_l2_is_the_per_movement_norm():
    nets = Networks.build(CONFIG, seed=0)
    x = torch.rand(4, 12, 2)
    c = torch.tensor([0.0, 1.0, 0.0, 1.0])
    with torch.no_grad():
        h_real = nets.encoder(x)
        args = (nets.posterior, nets.generator, x, h_real, c)
        l2, kl = paired_l2(*args, torch.Generator().manual_seed(0))
        square, _ = paired_l2(*args, torch.Generator().manual_seed(0), norm=False)
    assert l2.dim() == 0 and l2.item() > 0 and kl.item() >= 0
    # The mean per-movement norm is at most sqrt(T * E * mean square) (Jensen), and close
    # to it when the movements' errors are alike, as they are before training.
    bound = (12 * 4 * square.item()) ** 0.5
    assert 0.5 * bound <= l2.item() <= bound + 1e-6


def test_losses_are_finite_scalars_and_have_gradients():
    nets = Networks.build(CONFIG, seed=0)
    x = torch.rand(6, 12, 2)
    x[..., 1] = (x[..., 1] > 0.3).float()
    loss = autoencoder_loss(nets.encoder, nets.decoder, x, active_weight=0.1)
    loss.backward()
    assert loss.dim() == 0 and torch.isfinite(loss)
    assert nets.encoder.lstm.weight_ih_l0.grad is not None

    c = torch.tensor([0.0, 1.0, 0.0, 1.0, 0.0, 1.0])
    h_real = nets.encoder(x).detach()
    h_fake = nets.generator(draw_noise(6, CONFIG, torch.Generator().manual_seed(0)), c)
    d_loss = discriminator_loss(nets.discriminator, h_real, h_fake, c)
    adversarial = adversarial_loss(nets.discriminator, h_fake, c)
    l2, kl = paired_l2(nets.posterior, nets.generator, x, h_real, c, torch.Generator())
    assert all(torch.isfinite(v) for v in (d_loss, adversarial, l2, kl))
    (adversarial + 100.0 * l2 + kl).backward()
    assert nets.generator.lstm.weight_ih_l0.grad is not None
    assert nets.posterior.lstm.weight_ih_l0.grad is not None
    assert nets.discriminator.lstm.weight_ih_l0.grad is not None  # D is frozen by the caller


def test_style_critic_learns_real_styles_and_passes_gradients_to_the_generator():
    torch.manual_seed(0)
    nets = Networks.build(CONFIG, seed=0)
    critic = StyleCritic(CONFIG)
    c = torch.tensor([0.0, 1.0] * 8)
    # Two separable "styles" of embeddings: low and high values.
    h_real = torch.rand(16, 12, CONFIG.embedding) * 0.5 + 0.5 * c[:, None, None]
    optimizer = torch.optim.Adam(critic.parameters(), lr=1e-2)
    first = style_loss(critic, h_real, c).item()
    for _ in range(60):
        loss = style_loss(critic, h_real, c)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    assert style_loss(critic, h_real, c).item() < 0.5 * first

    h_fake = nets.generator(draw_noise(16, CONFIG, torch.Generator().manual_seed(0)), c)
    style_loss(critic, h_fake, c).backward()
    assert nets.generator.lstm.weight_ih_l0.grad is not None


def test_minibatch_std_lets_the_discriminator_see_a_collapsed_batch():
    # The same movement repeated has zero spread; with the statistic on, the
    # discriminator's logit for it depends on the rest of the batch, without it it does not.
    torch.manual_seed(0)
    varied = torch.rand(6, 12, 4)
    collapsed = varied[:1].expand(6, -1, -1)
    labels = torch.zeros(6)
    for enabled in (True, False):
        config = ModelConfig(
            max_len=12, hidden=8, embedding=4, noise=3, label=2, minibatch_std=enabled
        )
        discriminator = Networks.build(config, seed=0).discriminator
        with torch.no_grad():
            discriminator.out.weight[0, -1] = 1.0  # give the last input a visible weight
            alone = discriminator(collapsed, labels)[0]
            among_others = discriminator(varied, labels)[0]
        assert bool(torch.isfinite(alone)) and bool(torch.isfinite(among_others))
        assert (abs(float(alone - among_others)) > 1e-4) == enabled
    single = Networks.build(ModelConfig(max_len=12, hidden=8, embedding=4), seed=0)
    assert bool(torch.isfinite(single.discriminator(varied[:1], labels[:1])).all())
