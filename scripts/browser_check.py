"""Headless-Chromium screenshots of the report page and of the MLflow UI of a smoke run.

Called by scripts/browser_check.sh (which installs Chromium); run from the project root:

1. a smoke run, ``pipelines.run +debug=smoke dataset=hermes_uo_050_180_180``, into a temporary
   output folder (its own SQLite store and reports folder: the committed reports/ is untouched);
2. ``mlflow server`` on 127.0.0.1 over that store (own process group, job runner off);
3. screenshots: ``--reports`` (reports/index.html; skipped, and said so, while it does not
   exist), the MLflow experiment page, and the page of the run's first stage run;
4. the server is stopped and the temporary folder removed (``--keep`` keeps it).

A screenshot with fewer than ``MIN_COLOURS`` distinct colours counts as blank (a page that did
not render), and an ``<img src>`` of the report that names no file counts as missing; either
fails the check (exit 1).
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import urllib.parse
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # runnable from a checkout without `pip install -e .`
    sys.path.insert(0, str(ROOT))

from pipelines.mlflow_server import start_server, stop_server  # noqa: E402

MIN_COLOURS = 8
CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync", "--no-proxy-server",
                  "--hide-scrollbars")
WINDOW = "1400,900"
TALL = "1400,2000"  # run and comparison pages: their metrics table sits below the fold


def _args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--chromium", default=shutil.which("chromium") or "chromium")
    p.add_argument("--reports", type=Path, default=ROOT / "reports" / "index.html")
    p.add_argument("--out", type=Path, default=ROOT / "outputs" / "screenshots")
    p.add_argument("--experiment", help="run +experiment=NAME in smoke mode instead of ingest")
    p.add_argument("--budget-ms", type=int, default=20000,
                   help="virtual time Chromium gives a page's scripts before the screenshot")
    p.add_argument("--keep", action="store_true", help="keep the temporary run folder")
    return p.parse_args(argv)


def smoke_run(out: Path, experiment: str | None) -> str:
    uri = f"sqlite:///{out / 'mlflow.db'}"
    cmd = [sys.executable, "-m", "pipelines.run", "+debug=smoke",
           "dataset=hermes_uo_050_180_180", f"paths.output_dir={out}",
           f"paths.reports_dir={out / 'reports'}", f"mlflow.tracking_uri={uri}"]
    if experiment:
        cmd.insert(3, f"+experiment={experiment}")
    print("$ python", " ".join(cmd[1:]), flush=True)
    subprocess.run(cmd, cwd=ROOT, check=True, timeout=600)
    return uri


def mlflow_pages(uri: str, url: str) -> list[tuple[str, str, str]]:
    """(name, url, window size) of the runs list, the stages' comparison, the first stage run."""
    from mlflow.tracking import MlflowClient

    client = MlflowClient(uri)
    exp = next(e for e in client.search_experiments() if e.name != "Default")
    runs = client.search_runs([exp.experiment_id], order_by=["attributes.start_time ASC"])
    stage = next(r for r in runs if "mlflow.parentRunId" in r.data.tags)
    base = f"{url}/#/experiments/{exp.experiment_id}"
    ml = "?workflowType=machine_learning"  # MLflow 3's UI opens in its GenAI (traces) layout
    ids = [r.info.run_id for r in runs if "mlflow.parentRunId" in r.data.tags]
    compare = (f"{url}/#/compare-runs?runs={urllib.parse.quote(json.dumps(ids))}"
               f"&experiments={urllib.parse.quote(json.dumps([exp.experiment_id]))}")
    return [("mlflow_experiment", f"{base}/runs{ml}", WINDOW),
            ("mlflow_compare_stages", compare, TALL),
            ("mlflow_stage_run", f"{base}/runs/{stage.info.run_id}{ml}", TALL)]


def screenshot(chromium: str, url: str, png: Path, *, profile: Path, budget_ms: int,
               window: str = WINDOW) -> None:
    png.unlink(missing_ok=True)
    cmd = [chromium, *CHROMIUM_FLAGS, f"--window-size={window}", f"--user-data-dir={profile}",
           f"--virtual-time-budget={budget_ms}", f"--screenshot={png}", url]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    if not png.is_file():
        raise RuntimeError(f"chromium wrote no screenshot of {url}:\n{done.stderr[-2000:]}")


def missing_images(html: Path) -> list[str]:
    """``<img src>`` of a local page that point at no file (a figure not regenerated)."""
    from html.parser import HTMLParser

    class Images(HTMLParser):
        def __init__(self):
            super().__init__()
            self.src: list[str] = []

        def handle_starttag(self, tag, attrs):
            if tag == "img":
                self.src += [v for k, v in attrs if k == "src" and v]

    parser = Images()
    parser.feed(html.read_text(errors="replace"))
    local = [s for s in parser.src if not s.startswith(("http:", "https:", "data:"))]
    return [s for s in local if not (html.parent / urllib.parse.unquote(s)).is_file()]


def colours(png: Path) -> int:
    from PIL import Image

    with Image.open(png) as img:
        found = img.convert("RGB").getcolors(maxcolors=1 << 20)
    return len(found) if found else 1 << 20


def main(argv=None) -> int:
    args = _args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix="browser_check-"))
    shots: list[Path] = []
    failed = False
    try:
        pages: list[tuple[str, str, str]] = []
        if args.reports.is_file():
            pages.append(("reports_index", args.reports.resolve().as_uri(), WINDOW))
            broken = missing_images(args.reports)
            failed |= bool(broken)
            for src in broken:
                print(f"MISSING image {src} in {args.reports}")
        else:
            print(f"skipped: {args.reports} does not exist (yet)")
        uri = smoke_run(tmp / "out", args.experiment)
        proc, url = start_server(backend_uri=uri, folder=tmp)
        try:
            pages += mlflow_pages(uri, url)
            for name, page, window in pages:
                png = args.out / f"{name}.png"
                screenshot(args.chromium, page, png, profile=tmp / "chromium",
                           budget_ms=args.budget_ms, window=window)
                n = colours(png)
                ok = n >= MIN_COLOURS
                failed |= not ok
                shots.append(png)
                print(f"{'ok   ' if ok else 'BLANK'} {png} ({n} colours) <- {page}")
        finally:
            stop_server(proc)
    finally:
        if args.keep:
            print(f"kept: {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    return 1 if failed or not shots else 0


if __name__ == "__main__":
    sys.exit(main())
