#!/usr/bin/env python3
"""Trains LSTM-Buff in PyTorch on intentsim's features, writes it in intentsim's model file
layout with h5py, and lets the C++ predictor score it: the round trip between PyTorch and
`intentsim predict` / `intentsim evaluate`.

    PYTHONPATH=build/python python3 examples/python/train_torch.py \
        --data out/demo/data --train 1,2,4,5 --test 6,7 --out torch-buff.h5

1. features(recording, step=1) for every training pick segment: the raw per-goal features of
   every frame, whose mean normalises the inputs (as `intentsim train` computes it);
2. the selected inputs (gaze, cum_gaze, head_ori, rhand_euc, rhand_ori) at the ticks (every
   10th frame), cut into windows of at most 20 ticks, one sequence per goal, label 1 for the
   grasped goal; nn.LSTM(5, 20) + nn.Linear(20, 2), float64, Adam, class-balanced cross-entropy;
3. the model file: PyTorch's parameter names, gate order (i, f, g, o), the attributes of
   docs/predictor.md;
4. PyTorch's scores on the test recordings (the last 20 ticks re-run from a zero state at each
   tick, as the C++ buffer does) against `intentsim predict`'s: the largest difference must be
   below 1e-6 (exit 1 otherwise); then `intentsim evaluate` prints its AUC beside the baselines.
"""

import argparse
import json
import pathlib
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np
import torch

import intentsim

FEATURES = ["gaze", "cum_gaze", "head_ori", "rhand_euc", "rhand_ori"]  # the selected set
HIDDEN, WINDOW, STEP, STRIDE = 20, 20, 10, 10
TOLERANCE = 1e-6


def recordings(data, participants):
    """The recordings of `participants` in `data` (as `intentsim train` selects them)."""
    out = []
    for p in participants:
        prefixes = sorted(data.glob(f"p{p}_*_human_data.hdf5"))
        if not prefixes:
            sys.exit(f"train_torch.py: participant {p} has no recording in {data}")
        for f in prefixes:
            r = intentsim.read_recording(str(f)[: -len("_human_data.hdf5")])
            if r.has_gaze:  # recordings without gaze are skipped, like MoGaze p3
                out.append(r)
    return out


def feature_mean(train, columns):
    """Mean of each raw input over every frame and goal of the training pick segments; a mean
    that is not positive becomes 1."""
    total, count = np.zeros(len(intentsim.FEATURE_NAMES)), 0
    for r in train:
        for pick in intentsim.features(r, step=1):
            f = pick["features"]
            total += f.reshape(-1, f.shape[-1]).sum(axis=0)
            count += f.shape[0] * f.shape[1]
    mean = total / count
    mean[mean <= 0] = 1.0
    return mean[columns]


def windows(train, columns, mean):
    """Training windows: inputs (n x WINDOW x I, zero-padded at the end), loss weights
    (n x WINDOW) and labels (n)."""
    xs, ws, labels = [], [], []
    for r in train:
        for pick in intentsim.features(r, step=STEP):
            x = pick["features"][:, :, columns] / mean  # ticks x goals x inputs
            ticks = x.shape[0]
            for g in range(x.shape[1]):
                for end in range(ticks, 0, -STRIDE):
                    start = max(0, end - WINDOW)
                    seq = np.zeros((WINDOW, len(columns)))
                    seq[: end - start] = x[start:end, g]
                    w = np.zeros(WINDOW)
                    w[max(0, end - STRIDE) - start : end - start] = 1.0
                    xs.append(seq)
                    ws.append(w / w.sum())
                    labels.append(1 if g == pick["goal"] else 0)
    return (torch.tensor(np.array(xs)), torch.tensor(np.array(ws)),
            torch.tensor(labels, dtype=torch.long))


def train_model(x, w, labels, epochs, seed):
    torch.manual_seed(seed)
    lstm = torch.nn.LSTM(x.shape[-1], HIDDEN, batch_first=True).double()
    fc = torch.nn.Linear(HIDDEN, 2).double()
    optimiser = torch.optim.Adam([*lstm.parameters(), *fc.parameters()], lr=1e-3)
    positives = float(labels.sum())
    class_weight = torch.tensor([len(labels) / (2 * (len(labels) - positives)),
                                 len(labels) / (2 * positives)], dtype=torch.float64)
    generator = torch.Generator().manual_seed(seed)
    for epoch in range(epochs):
        order = torch.randperm(len(labels), generator=generator)
        total = 0.0
        for batch in order.split(32):
            h, _ = lstm(x[batch])
            logp = torch.log_softmax(fc(h), dim=-1)  # batch x WINDOW x 2
            nll = -logp.gather(2, labels[batch, None, None].expand(-1, WINDOW, 1))[..., 0]
            loss = (class_weight[labels[batch]][:, None] * w[batch] * nll).sum() / len(batch)
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            total += float(loss) * len(batch)
        print(f"epoch {epoch + 1}/{epochs}: loss {total / len(labels):.4f}")
    return lstm, fc


def write_model(path, lstm, fc, mean):
    """The model file of docs/predictor.md, written the way a PyTorch user would."""
    with h5py.File(path, "w") as f:
        for name, value in lstm.state_dict().items():
            f[name] = value.numpy()
        f["fc_weight"] = fc.weight.detach().numpy()
        f["fc_bias"] = fc.bias.detach().numpy()
        f["feature_mean"] = mean
        f.attrs["format"] = "intentsim-lstm-ensemble"
        f.attrs["format_version"] = 2
        f.attrs["feature_names"] = FEATURES
        f.attrs["variant"] = "lstm-buff"
        f.attrs["hidden_size"] = HIDDEN
        f.attrs["window"] = WINDOW
        f.attrs["sample_step"] = STEP
        f.attrs["ray_distance"] = "line"


@torch.no_grad()
def torch_scores(recording, lstm, fc, columns, mean):
    """PyTorch's goal probabilities per tick of each pick segment (ticks x goals): at each tick
    the last WINDOW inputs from a zero state, the goals as the batch."""
    out = []
    for pick in intentsim.features(recording, step=STEP):
        x = torch.tensor(pick["features"][:, :, columns] / mean)  # ticks x goals x inputs
        scores = np.zeros(x.shape[:2])
        for t in range(x.shape[0]):
            h, _ = lstm(x[max(0, t + 1 - WINDOW) : t + 1].transpose(0, 1))  # goals x window x I
            scores[t] = torch.softmax(fc(h[:, -1]), dim=-1)[:, 1].numpy()
        out.append(scores)
    return out


def command(binary, *args):
    """Runs an intentsim subcommand quietly; its error message ends the script."""
    result = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(result.stderr.strip() or f"train_torch.py: {binary} {args[0]} failed")


def main():
    here = pathlib.Path(__file__).resolve().parents[2]
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", required=True, type=pathlib.Path, help="folder of recordings")
    parser.add_argument("--train", default="1,2,4,5", help="training participants")
    parser.add_argument("--test", default="6,7", help="test participants")
    parser.add_argument("--out", required=True, type=pathlib.Path, help="model file to write")
    parser.add_argument("--epochs", type=int, default=5)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--intentsim", default=shutil.which("intentsim") or here / "build/apps/intentsim",
                        help="the intentsim command (default: on PATH, else build/apps/intentsim)")
    parser.add_argument("--scores-json", type=pathlib.Path,
                        help="also write PyTorch's test scores here ({recording: [ticks x goals] "
                             "per pick segment})")
    args = parser.parse_args()
    torch.set_num_threads(1)

    columns = [intentsim.FEATURE_NAMES.index(n) for n in FEATURES]
    train = recordings(args.data, [int(p) for p in args.train.split(",")])
    test = recordings(args.data, [int(p) for p in args.test.split(",")])
    mean = feature_mean(train, columns)
    x, w, labels = windows(train, columns, mean)
    print(f"{len(train)} training recordings, {len(labels)} windows of at most {WINDOW} ticks")
    lstm, fc = train_model(x, w, labels, args.epochs, args.seed)
    write_model(args.out, lstm, fc, mean)
    print(f"wrote {args.out}")

    # The C++ predictor on the file PyTorch wrote.
    worst, ours = 0.0, {}
    with tempfile.TemporaryDirectory() as tmp:
        for r in test:
            mine = torch_scores(r, lstm, fc, columns, mean)
            ours[r.name] = [s.tolist() for s in mine]
            out = pathlib.Path(tmp) / f"{r.name}.json"
            command(args.intentsim, "predict", "--model", args.out, "--data", args.data,
                    "--recording", r.name, "--json", out)
            theirs = [np.array([t["scores"] for t in s["ticks"]])
                      for s in json.loads(out.read_text())["segments"]]
            if [s.shape for s in theirs] != [s.shape for s in mine]:
                sys.exit(f"train_torch.py: {r.name}: the C++ ticks differ from PyTorch's")
            worst = max([worst, *(float(np.abs(a - b).max()) for a, b in zip(mine, theirs))])
        evaluation = pathlib.Path(tmp) / "evaluate.json"
        command(args.intentsim, "evaluate", "--data", args.data, "--participants", args.test,
                "--models", args.out, "--json", evaluation)
        objects = json.loads(evaluation.read_text())["objects"]
    if args.scores_json:
        args.scores_json.write_text(json.dumps(ours))
    print(f"max |PyTorch - C++| score over {sum(len(v) for v in ours.values())} test pick "
          f"segments: {worst:.3g}")
    name = args.out.stem
    print(f"intentsim evaluate: {name} object AUC {objects[name]['auc']:.1f}, gaze baseline "
          f"{objects['gaze']['auc']:.1f} (of 360)")
    if worst > TOLERANCE:
        sys.exit(f"train_torch.py: PyTorch and the C++ predictor differ by {worst:.3g} > "
                 f"{TOLERANCE}")


if __name__ == "__main__":
    main()
