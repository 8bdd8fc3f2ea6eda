"""poet report: the page of a tiny sweep opened in a real headless browser (Chromium), a run in progress
marked, and bad input refused with one line and nothing written."""

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from tests.helpers import TINY, kill_after_two_iterations, run_poet, shared_fixture

# A shorter run than TINY's: the page needs runs with tests, not learning.
REPORT_TINY = {**TINY, "budget_env_steps": 1200}


@pytest.fixture(scope="module")
def tiny_sweep(tmp_path_factory):
    """A finished sweep of two algorithms x two seeds, and one run killed before its budget (made once in the
    session; the tests only read them)."""
    def make(folder):
        config = folder / "tiny.json"
        config.write_text(json.dumps(REPORT_TINY))
        sweep = folder / "sweep"
        done = run_poet("sweep", "--algorithms", "random,levels", "--seeds", "0,1", "--budget", "quick", "--config",
                        str(config), "--out", str(sweep), "--local", "--no-progress", timeout=900)
        assert done.returncode == 0, done.stderr
        made = sorted(sweep.glob("*/seed_*"))
        assert len(made) == 4 and all(list(run.glob("events.out.tfevents.*")) for run in made)  # each run's events
        going = folder / "going" / "random"
        going.parent.mkdir()
        kill_after_two_iterations([sys.executable, "-m", "poet", "run", "random", "--out", str(going), "--config",
                                   str(config), "--local", "--no-progress", "--seed", "5"], going)

    folder = shared_fixture(tmp_path_factory, "report", make)
    return folder / "sweep", folder / "going" / "random"


def chromium():
    """Debian's Chromium (``.ci/run`` installs it); a skip where it is missing, a failure under CI."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    if os.environ.get("POET_REQUIRE_BROWSER"):
        pytest.fail("no Chromium on this machine: .ci/run installs the distribution's chromium package")
    pytest.skip("no Chromium on this machine (.ci/run installs the distribution's chromium package)")


# No traffic leaves the machine: every host name resolves to nothing, any other request goes to a closed
# loopback port, and the browser's own background services are off.
BROWSER_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--disable-default-apps", "--disable-extensions",
                 "--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=127.0.0.1:9", "--mute-audio"]

# Set on <body> once the page has loaded: how many images it has, which of them did not load, the widest one's
# own width, and where the summary ends in the window (the first screen: 1400 x 900).
IMAGE_CHECK = """<script>window.addEventListener("load", () => {
  const images = Array.from(document.images);
  document.body.dataset.images = images.length;
  document.body.dataset.broken = images.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src).join(" ");
  document.body.dataset.widest = Math.max(0, ...images.map(i => i.naturalWidth));
  document.body.dataset.shown = Math.min(...images.map(i => i.width / Math.max(1, i.naturalWidth)));
  const summary = document.getElementById("summary");
  document.body.dataset.summaryBottom = summary ? Math.ceil(summary.getBoundingClientRect().bottom) : -1;
  document.body.dataset.window = window.innerHeight;
});</script>"""
FIRST_SCREEN = (1400, 900)


def open_in_browser(page, tmp_path):
    """(the DOM after the page loaded, a screenshot as an array) of ``page`` in headless Chromium."""
    from PIL import Image

    browser = chromium()
    checked = page.with_name("checked.html")  # the page plus the check, beside it, so its relative images resolve
    checked.write_text(page.read_text().replace("</body>", IMAGE_CHECK + "</body>"))
    home = tmp_path / "browser"  # its own profile, nothing of the user's
    common = [browser, *BROWSER_FLAGS, f"--user-data-dir={home}", "--virtual-time-budget=20000"]
    dom = subprocess.run([*common, "--window-size={},{}".format(*FIRST_SCREEN), "--dump-dom", checked.as_uri()],
                         capture_output=True, text=True, timeout=180)
    assert dom.returncode == 0, dom.stderr[-2000:]
    shot = tmp_path / "screenshot.png"
    taken = subprocess.run([*common, f"--screenshot={shot}", "--window-size=1280,2400", page.as_uri()],
                           capture_output=True, text=True, timeout=180)
    assert taken.returncode == 0 and shot.is_file(), taken.stderr[-2000:]
    checked.unlink()
    return dom.stdout, np.asarray(Image.open(shot).convert("RGB"))


@pytest.mark.slow
def test_the_report_of_a_sweep_opens_in_a_browser_with_every_image(tiny_sweep, tmp_path):
    import re

    sweep, going = tiny_sweep
    out = tmp_path / "page"
    made = run_poet("report", str(sweep), str(going), "--out", str(out), "--reps", "300", timeout=900)
    assert made.returncode == 0, made.stderr
    page = out / "index.html"
    text = page.read_text()
    for heading in ("Summary", "What was run", "Comparison at", "Learning curves", "What each algorithm trained on",
                    "best agent of each algorithm"):
        assert heading in text
    assert "in progress" in text  # the killed run, shown as far as it got
    assert "http://" not in text and "https://" not in text  # nothing from the network
    names = set(re.findall(r"src='([^']+)'", text))
    assert {name for name in names if name.endswith(".gif")} and {name for name in names if name.endswith(".png")}
    assert all((out / name).is_file() for name in names)
    dom, screenshot = open_in_browser(page, tmp_path)
    count = int(re.search(r'data-images="(\d+)"', dom).group(1))
    assert count == len(re.findall(r"<img ", text)) and count >= 6
    assert 'data-broken=""' in dom, re.search(r'data-broken="([^"]*)"', dom).group(1)
    assert_first_screen(dom)
    # Not blank: text and figures in many colours, not one background.
    assert screenshot.std() > 20 and len(np.unique(screenshot.reshape(-1, 3), axis=0)) > 200


def assert_first_screen(dom: str) -> None:
    """The page as Chromium laid it out at FIRST_SCREEN: the summary ends within the window, and every image is
    shown at its own size (its text as legible as drawn)."""
    import re

    found = {key: float(re.search(rf'data-{key}="([^"]*)"', dom).group(1))
             for key in ("summary-bottom", "window", "widest", "shown")}
    # Headless Chromium keeps some of the window's height for itself: the page's own height is a little less.
    assert 0.8 * FIRST_SCREEN[1] <= found["window"] <= FIRST_SCREEN[1], found
    assert 0 < found["summary-bottom"] <= found["window"], found
    assert found["shown"] == 1.0 and found["widest"] <= 1240, found


@pytest.mark.slow
def test_a_folder_of_arms_is_named_by_its_folders_and_the_page_says_which_is_the_reference(tiny_sweep, tmp_path):
    import re

    sweep, _ = tiny_sweep
    arms = tmp_path / "arms"
    shutil.copytree(sweep / "random", arms / "box")
    shutil.copytree(sweep / "levels", arms / "levels_deep")
    compared = run_poet("compare", str(arms), "--reps", "200")
    assert compared.returncode == 0, compared.stderr
    assert "box" in compared.stdout and "levels_deep" in compared.stdout
    assert not re.search(r"^\s+random\b", compared.stdout, re.M)  # the arm's folder, not its algorithm
    assert compared.stdout.startswith("reference: box, the first arm given, since no arm is labelled random")
    labelled = run_poet("compare", str(arms / "box"), str(arms / "levels_deep"), "--label", "a", "--label", "b",
                        "--reference", "b", "--reps", "200")
    assert labelled.returncode == 0 and re.search(r"^\s+a\b", labelled.stdout, re.M), labelled.stdout
    out = tmp_path / "page"
    made = run_poet("report", str(arms), "--out", str(out), "--reps", "200", "--no-rollouts")
    assert made.returncode == 0, made.stderr
    text = (out / "index.html").read_text()
    summary = text[text.index("<section id=summary>"):text.index("</section>")]
    assert "2 arms (box, levels_deep)" in summary and "Reference: box, the first arm given, since no arm is " \
        "labelled random" in summary
    assert summary.count("<li>") == 6 and "levels_deep likeliest to beat box, P = " in summary  # 2 sets x 3 metrics
    dom, _ = open_in_browser(out / "index.html", tmp_path)
    assert_first_screen(dom)
    again = run_poet("report", str(arms), "--out", str(tmp_path / "page2"), "--reps", "200", "--no-rollouts",
                     "--reference", "levels_deep")
    assert again.returncode == 0 and "Reference: levels_deep, as asked" in (tmp_path / "page2/index.html").read_text()


@pytest.mark.slow
def test_a_report_again_replaces_the_earlier_one(tiny_sweep, tmp_path):
    sweep, _ = tiny_sweep
    out = tmp_path / "page"
    for _ in range(2):
        made = run_poet("report", str(sweep), "--out", str(out), "--reps", "200", "--no-rollouts")
        assert made.returncode == 0, made.stderr
    assert (out / "index.html").is_file() and not list(tmp_path.glob("*.building"))
    assert "best agent of each algorithm" not in (out / "index.html").read_text()


def test_bad_input_is_one_line_exit_2_and_nothing_written(tiny_sweep, tmp_path):
    sweep, going = tiny_sweep
    out = tmp_path / "page"
    empty = tmp_path / "empty"
    empty.mkdir()
    # A run of another hand-made test set.
    other = tmp_path / "other"
    shutil.copytree(sweep / "random" / "seed_0", other)
    info = json.loads((other / "run.json").read_text())
    info["test_set"] = info["test_set"][:1]
    (other / "run.json").write_text(json.dumps(info))
    # A run that has started but taken no test.
    untested = tmp_path / "untested"
    shutil.copytree(sweep / "random" / "seed_1", untested)
    (untested / "test.csv").write_text((untested / "test.csv").read_text().splitlines()[0] + "\n")
    # A folder that holds something else.
    stranger = tmp_path / "stranger"
    stranger.mkdir()
    (stranger / "notes.txt").write_text("mine")
    cases = [((str(empty),), "holds no run"), ((str(sweep), str(other)), "different handmade test sets"),
             ((str(untested),), "no test-set row yet"), ((str(tmp_path / "nowhere"),), "does not exist"),
             ((str(sweep), "--reference", "accel"), "unknown reference 'accel'"),
             ((str(sweep), "--label", "a", "--label", "b"), "2 label(s) for 1 path(s)")]
    for dirs, message in cases:
        result = run_poet("report", *dirs, "--out", str(out), "--no-rollouts")
        assert result.returncode == 2 and message in result.stderr, (dirs, result.stderr)
        assert len(result.stderr.strip().splitlines()) == 1 and not out.exists()
    result = run_poet("report", str(sweep), "--out", str(stranger), "--no-rollouts")
    assert result.returncode == 2 and "holds no report" in result.stderr
    assert [p.name for p in stranger.iterdir()] == ["notes.txt"]
