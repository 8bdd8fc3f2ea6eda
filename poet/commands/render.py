"""Animated rollouts: one episode of a policy as a GIF, the camera following the robot (written with Pillow)."""

from __future__ import annotations

from pathlib import Path

from envs import A1TerrainEnv
from poet.learner.rollout import run_episode
from poet.records.config import ConfigError
from policies.files import env_settings_of, load_policy
from policies.network import GRUPolicy
from policies.normalizer import Normalizer

STEPS_PER_SECOND = 60  # the policy's rate: one frame per env step at most


def render_gif(policy_path, encoding, out_path, *, seed: int = 0, terrain_seed: int = 0, fps: int = 15,
               width: int = 240, seconds: float = 7.0) -> dict:
    """Run one unperturbed episode of ``policy_path`` on ``encoding`` and write it as a looping GIF.

    A frame every ``60 / fps`` env steps, played at ``fps``, so the GIF runs
    in real time; ``width`` x ``3/4 width`` pixels; the first ``seconds`` of
    the episode (at most its 7 s).  Returns frames, bytes, distance and fell.
    """
    from PIL import Image

    if not 1 <= fps <= STEPS_PER_SECOND:
        raise ConfigError(f"--fps must be between 1 and {STEPS_PER_SECOND}, got {fps}")
    if not 32 <= width <= 1280:
        raise ConfigError(f"--width must be between 32 and 1280 pixels, got {width}")
    if not 0 < seconds <= 7.0:
        raise ConfigError(f"--seconds must be in (0, 7], got {seconds}")
    out_path = Path(out_path)
    if out_path.suffix.lower() != ".gif":
        raise ConfigError(f"--out must name a .gif file, got {out_path}")
    params, stats, metadata = load_policy(policy_path)
    policy = GRUPolicy(params, Normalizer(stats), env_settings=env_settings_of(metadata))
    every = max(1, round(STEPS_PER_SECOND / fps))
    height = width * 3 // 4
    frames = []

    def grab(env, info) -> None:
        if (info["steps"] - 1) % every == 0:  # after steps 1, 1 + every, ...
            frames.append(Image.fromarray(env.render(width=width, height=height)))

    env = A1TerrainEnv(random_pushes=False, randomize_friction=False)
    env.configure(max_steps=max(1, round(seconds * STEPS_PER_SECOND)))
    try:
        result = run_episode(env, policy, seed=seed, options={"encoding": list(encoding), "terrain_seed": terrain_seed},
                             observer=grab)
    finally:
        env.close()
    # One shared palette keeps the file small and the colours steady from frame to frame.
    palette = frames[len(frames) // 2].quantize(colors=128, method=Image.Quantize.MEDIANCUT)
    quantized = [frame.quantize(palette=palette, dither=Image.Dither.NONE) for frame in frames]
    out_path.parent.mkdir(parents=True, exist_ok=True)
    temporary = out_path.with_name(out_path.name + ".tmp")
    quantized[0].save(temporary, format="GIF", save_all=True, append_images=quantized[1:],
                      duration=round(1000 * every / STEPS_PER_SECOND), loop=0, optimize=True)
    temporary.replace(out_path)
    return {"frames": len(frames), "bytes": out_path.stat().st_size, "distance": result.distance, "fell": result.fell}
