"""intentsim from Python: MoGaze recordings as numpy arrays, the predictor's frame stream and
features, synthetic episodes, models, evaluation and headless rendering, over the C++ core.

    import intentsim
    r = intentsim.read_recording("out/demo/data/p6_1")
    r.joints.shape                      # (frames, 66), a read-only view of the C++ data
    picks = intentsim.features(r)       # per pick segment: ticks x goals x 16 features
    model = intentsim.load_model("out/demo/models/lstm-buff.h5")
    scores = model.predict(r)[0]["scores"]
    image = intentsim.render(r, 900, model=model)   # height x width x 3, uint8

C++ errors arrive as ValueError (bad input), IndexError (out of range) or RuntimeError (files,
formats) with the C++ message. See docs/python.md.
"""

from ._core import (  # noqa: F401  (the public API)
    FEATURE_NAMES,
    FPS,
    TRACKED_JOINTS,
    Frame,
    FrameStream,
    GazeHit,
    Model,
    Recording,
    evaluate,
    features,
    generate,
    load_model,
    read_recording,
    render,
    simulate_episode,
    write_recording,
)

__all__ = [
    "FEATURE_NAMES",
    "FPS",
    "TRACKED_JOINTS",
    "Frame",
    "FrameStream",
    "GazeHit",
    "Model",
    "Recording",
    "evaluate",
    "features",
    "generate",
    "load_model",
    "read_recording",
    "render",
    "simulate_episode",
    "write_recording",
]
