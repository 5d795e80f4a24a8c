"""Publishing: figures to ``reports/figures/`` with their provenance, and ``reports/index.html``.

Every published figure gets a ``<figure>.json`` beside it: the MLflow run (and experiment)
that produced it, the stage, its cache key and parameters, and the invocation's git revision,
so a figure can always be traced to the run and config behind it. ``write_index`` builds a
static page (no server needed) with each figure, the D4.3 figure it reproduces, its caption,
the headline numbers beside the published ones where D4.3 or the reference notes give them,
and links to the runs in the MLflow UI.
"""

from __future__ import annotations

import html
import json
import shutil
from pathlib import Path

from crowdkit.prediction.published import PUBLISHED as PUBLISHED_PREDICTION
from pipelines.dag import FIGURES, Stage, StageResult

# file-name prefix -> (D4.3 figure, caption)
CATALOG = {
    "fig08": ("Figure 8", "Social-Ways samples (magenta, K=128) for a test agent, with the "
                          "observation (blue), ground truth (cyan) and constant velocity "
                          "(orange)."),
    "fig09": ("Figure 9", "The toy multi-modal trajectories: 6 conditions, 3 modes each."),
    "fig12": ("Figure 12", "Samples of each GAN variant on the toy set at a few iterations."),
    "fig13": ("Figure 13", "1-NN accuracy (50 % is ideal) and EMD over training, per GAN variant."),
    "fig18": ("Figure 18", "Strong (left) and absent (right) social-tie densities p(delta|tau, H) "
                           "in the agent's frame (heading up), per dataset."),
    "fig19": ("Figure 19", "One frame: strong ties (green) and the communities they form."),
    "fig21": ("Figure 21", "Occlusion severity seen by a robot replacing each pedestrian in turn: "
                           "fully visible 0-15 %, partially 15-50 %, largely 50-85 %, fully 85-100 "
                           "%."),
    "fig22": ("Figure 22", "Normalised entropy of the strong and absent tie distributions "
                           "(lower = more structured)."),
    "fig23": ("Figure 23", "Occupancy-map MSE per robot trajectory against the local density "
                           "at the robot: ours, PCF and Vanilla-MOT."),
    "fig24": ("Figure 24", "Imputation frames: true crowd, detections, blind spots, q(x) and "
                           "imputed agents."),
    "fig27": ("Figure 27", "One algorithm, eight crowd simulators: the shipped policies on the "
                           "same scenario for 100 s; whole trajectories, goals as crosses, final "
                           "positions as disks (outlined: not at the goal). Table: agents at "
                           "goal, last arrival (s), mean speed on the way (m/s), minimum "
                           "clearance (m, < 0: overlap), pair-steps overlapping > 1 cm."),
    "fig35": ("Figure 35", "General profiles of the robot controllers in the challenge scenarios."),
    "fig36": ("Figure 36", "Energetic profiles of the robot controllers."),
}

# What D4.3 or the reference notes publish, beside which our numbers are shown.
PUBLISHED = {
    "evaluate": " ".join(
        f"{p.method}: {p.average[0]:.2f}/{p.average[1]:.2f} m (best-of-{p.k} average per "
        f"{p.counting}; protocol difference: {p.difference})." for p in PUBLISHED_PREDICTION),
    "occlusion": "D4.3: HERMES sequences show severe occlusion, ETH and Zara do not.",
    "ties": "D4.3: strong ties are more structured (lower entropy) than absent ties.",
    "impute": "D4.3: ours improves on Vanilla-MOT and PCF on HERMES, not on ETH.",
    "toy": "D4.3: InfoGAN keeps the modes (1-NN accuracy nearer 50 %, lower EMD) better than "
           "Vanilla-GAN and the other baselines.",
    "challenge": "D4.3 Figures 35, 36: profiles per controller (no numbers in the text).",
    "policies": "UMANS C++ single thread (agent-steps/s, 500 agents): PowerLaw 719k, ORCA 563k, "
                "SocialForces 455k, Dutra 412k, Moussaid 56k, PLEdestrians 33k, "
                "Karamouzas 22k, RVO 21k.",
}


def publish_figures(results: dict[str, StageResult], stages: dict[str, Stage], *,
                    reports_dir: Path, experiment_id: str | None, git_revision: str,
                    run_exists=lambda run_id: True) -> list[Path]:
    """Copy each stage's figures to ``<reports_dir>/figures/<stage name>/`` with provenance
    (the MLflow run only where ``run_exists(run_id)``: no link to a run that is not there)."""
    written = []
    for res in results.values():
        src = res.out_dir / FIGURES
        if not src.is_dir():
            continue
        run_id = res.run_id if run_exists(res.run_id) else None
        dst = reports_dir / FIGURES / res.name
        dst.mkdir(parents=True, exist_ok=True)
        for fig in sorted([*src.glob("*.png"), *src.glob("*.gif")]):
            shutil.copyfile(fig, dst / fig.name)
            if fig.with_suffix(".csv").is_file():  # a table shown beside the figure
                shutil.copyfile(fig.with_suffix(".csv"), dst / (fig.stem + ".csv"))
            provenance = {
                "figure": fig.name, "stage": res.name, "cache_key": res.key,
                "mlflow_run_id": run_id,
                "mlflow_experiment_id": experiment_id, "git_revision": git_revision,
                "params": dict(stages[res.name].params) if res.name in stages else None,
            }
            (dst / (fig.stem + ".json")).write_text(json.dumps(provenance, indent=2,
                                                               sort_keys=True, default=str) + "\n")
            written.append(dst / fig.name)
    return written


def _metrics_html(metrics: dict[str, float], limit: int = 14) -> str:
    items = sorted(metrics.items())[:limit]
    return "".join(f"<code>{html.escape(k)}</code> = {v:.4g}<br>" for k, v in items)


def _table_html(path: Path) -> str:
    """A figure's CSV table (first row: header) as an HTML table, or "" when there is none."""
    if not path.is_file():
        return ""
    import csv

    rows = list(csv.reader(path.read_text().splitlines()))
    head = "".join(f"<th>{html.escape(c)}</th>" for c in rows[0])
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>"
                   for r in rows[1:])
    return f'<table class="tab"><tr>{head}</tr>{body}</table>'


def write_index(results: dict[str, StageResult], *, reports_dir: Path, title: str,
                ui_url: str, experiment_id: str | None) -> Path:
    """reports/index.html: every published figure with caption, numbers and run links."""
    blocks = []  # (D4.3 figure number, stage, html)
    for res in sorted(results.values(), key=lambda r: r.name):
        src = reports_dir / FIGURES / res.name
        kind = res.name.split("/")[0]
        for fig in sorted(src.glob("fig*.png")) if src.is_dir() else []:
            d43, caption = CATALOG.get(fig.name[:5], ("", ""))
            run_id = json.loads((src / (fig.stem + ".json")).read_text()).get("mlflow_run_id")
            link = (f'<a href="{ui_url}/#/experiments/{experiment_id}/runs/{run_id}">MLflow run '
                    f"{run_id[:8]}</a>" if run_id and experiment_id else "")
            published = PUBLISHED.get(kind, "")
            blocks.append((int(fig.name[3:5]) if fig.name[3:5].isdigit() else 99, res.name,
                f'<section><h2>{html.escape(d43)} &middot; {html.escape(res.name)}</h2>'
                f'<div class="fig"><img src="{FIGURES}/{html.escape(res.name)}/{fig.name}" '
                f'alt="{fig.name}">{_table_html(src / (fig.stem + ".csv"))}</div>'
                f"<p>{html.escape(caption)}</p>"
                f'<div class="nums"><b>ours</b><br>{_metrics_html(dict(res.metrics))}</div>'
                + (f'<div class="nums"><b>published</b><br>{html.escape(published)}</div>'
                   if published else "")
                + f"<p>{link} &middot; cache key <code>{res.key}</code></p></section>"))
        anims = sorted(src.glob("anim_*.gif")) if src.is_dir() else []
        if anims:  # episode animations (the challenge's best and worst episodes)
            blocks.append((100, res.name, f"<section><h2>Episodes &middot; {html.escape(res.name)}"
                           "</h2>" + "".join(
                               f'<figure style="display:inline-block;width:32%;margin:0">'
                               f'<img src="{FIGURES}/{html.escape(res.name)}/{a.name}" '
                               f'alt="{a.name}"><figcaption>{html.escape(a.stem[5:])}'
                               "</figcaption></figure>" for a in anims) + "</section>"))
    page = f"""<!doctype html>
<html><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}}
section{{border-top:1px solid #ccc;padding:.5em 0}} img{{max-width:100%}}
.nums{{display:inline-block;vertical-align:top;width:48%;font-size:.85em}}
.fig{{display:flex;gap:1em;align-items:flex-start}} .fig img{{min-width:0;flex:1}}
.tab{{border-collapse:collapse;font-size:.8em}} .tab td,.tab th{{border:1px solid #ccc;padding:2px 6px;text-align:right}}</style></head>
<body><h1>{html.escape(title)}</h1>
<p>Regenerated by <code>python -m pipelines.run +experiment=paper_figures</code>. Each figure's
provenance (MLflow run, stage parameters, cache key) is in the <code>.json</code> beside it.
Run links open the MLflow UI started with
<code>mlflow ui --backend-store-uri sqlite:///outputs/mlflow.db</code>.</p>
{''.join(b for *_, b in sorted(blocks))}
</body></html>
"""  # noqa: E501 (the page's bytes)
    path = reports_dir / "index.html"
    path.write_text(page)
    return path
