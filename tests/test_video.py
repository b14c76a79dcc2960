"""`autoland fly --video`: the approach rendered after the run from the recorded truth.

Most tests use a synthetic run (a straight 3° glide path 800 m out, 0.6 s long, with the
recorder's columns) so that rendering stays at a few frames; one flies a short real approach
through the CLI. Panels are small (160 px wide) except where the native panel is the point.
"""

import dataclasses
import errno
import json
import math
import os
import subprocess
import sys

import cv2
import numpy as np
import pytest

from autoland.rng import module_rngs, run_seed_sequence
from autoland.sim.cli import render_video_cli
from autoland.sim.recorder import STAGES
from autoland.sim.result import RunResult, VisionFrame, VisionLog
from autoland.sim.scenario import Scenario
from autoland.sim.video import (
    ApproachVideo,
    VideoError,
    check_video_path,
    frame_times,
    overlay_at,
    render_video,
    video_rng,
)
from autoland.sim.vision import VisionConfig

DURATION_S = 0.6
PANEL_PX = 160


def synthetic_run(detections: bool = True) -> RunResult:
    """A recorded approach: 60 Hz ticks along a 3° glide path from 800 m before the aim
    point, with ΔY/ΔZ ramps distinct at every tick and a stage change at 0.3 s."""
    t = np.arange(0.0, DURATION_S + 1e-9, 1.0 / 60.0)
    x = -740.0 + 20.0 * t
    y = 1.0 + (60.0 - x) * math.tan(math.radians(3.0))
    stage = np.where(t < 0.3, STAGES.index("approach"), STAGES.index("final")).astype(float)
    series = {
        "t_s": t,
        "x_m": x,
        "y_m": y,
        "z_m": 0.5 - 0.2 * t,
        "yaw_deg": np.full_like(t, 0.5),
        "pitch_deg": np.full_like(t, 1.0),
        "roll_deg": np.full_like(t, -1.0),
        "dy_m": 0.1 + t,
        "dz_m": -0.3 * t,
        "wheel_height_m": y - 0.9,
        "height_agl_m": y,
        "stage": stage,
    }
    summary = {
        "success": True,
        "reason": "",
        "stages": [
            {"t_s": 0.0, "stage": "approach", "section": "localiser", "phase": "capture"},
            {"t_s": 0.0, "stage": "approach", "section": "glide-path", "phase": "capture"},
            {"t_s": 0.3, "stage": "final", "section": "glide-path", "phase": "track"},
        ],
    }
    frames = []
    if detections:
        # Camera frames at 25 Hz without the centroids they were solved from.
        frames = [VisionFrame(t_s=float(tc), tracking=i > 0, n_found=3, has_fix=True,
                              accepted=i != 5, range_m=0.0, fix_error_m=(0.0, 0.0, 0.0))
                  for i, tc in enumerate(np.arange(0.0, DURATION_S, 0.04))]
    return RunResult(summary=summary, series=series, vision=VisionLog(tuple(frames)))


SCENARIO = Scenario(navigator="vision-ins", vision=VisionConfig(visibility_m=10000.0), seed=3)


@pytest.fixture(scope="module")
def run_result():
    return synthetic_run()


@pytest.fixture(scope="module")
def video(run_result):
    v = ApproachVideo(run_result, SCENARIO, panel_width_px=PANEL_PX)
    yield v
    v.close()


# -- the file ---------------------------------------------------------------------------------
@pytest.mark.parametrize("suffix", [".mp4", ".avi"])
def test_video_file_has_the_expected_frames_and_size(run_result, video, tmp_path, suffix):
    fps = 10.0
    path = tmp_path / f"approach{suffix}"
    info = video.write(path, fps)
    assert path.exists() and info.size_bytes == path.stat().st_size > 0
    assert not list(tmp_path.glob(".*part*"))  # written atomically, the temp file renamed
    cap = cv2.VideoCapture(str(path))
    assert cap.isOpened()
    frames = []
    while True:
        ok, img = cap.read()
        if not ok:
            break
        frames.append(img)
    cap.release()
    # Duration × fps within one frame (floor(0.6 × 10) + 1 = 7 frames: 0.0 ... 0.6 s).
    assert abs(len(frames) - DURATION_S * fps) <= 1
    assert len(frames) == info.n_frames == len(frame_times(run_result.series, fps))
    width = 2 * PANEL_PX if video.has_visible else PANEL_PX
    assert frames[0].shape == (128, width, 3)  # the sensor's 640:512 aspect
    assert (info.width_px, info.height_px) == (width, 128)


def test_png_still(video, tmp_path):
    path = tmp_path / "still.png"
    info = video.write(path, still_t_s=0.2)
    img = cv2.imread(str(path))
    assert info.n_frames == 1 and img.shape[:2] == (128, info.width_px)


# -- what the frames show ---------------------------------------------------------------------
def test_overlay_values_are_the_series_values(run_result, video):
    s = run_result.series
    for t in frame_times(s, 10.0):
        ov = overlay_at(run_result, float(t))
        i = int(np.argmin(np.abs(s["t_s"] - t)))  # the nearest recorded tick
        assert ov.row == i and ov.t_s == s["t_s"][i]
        assert ov.dy_m == s["dy_m"][i] and ov.dz_m == s["dz_m"][i]
        assert ov.height_m == s["wheel_height_m"][i]
        assert ov.range_m == pytest.approx(math.dist((s["x_m"][i], s["y_m"][i], s["z_m"][i]),
                                                     (0, 0, 0)), rel=1e-12)
        expected = "final/glide-path/track" if s["t_s"][i] >= 0.3 else \
            "approach/glide-path/capture"
        assert ov.mode == expected and ov.stage == STAGES[int(s["stage"][i])]
        text = "\n".join(ov.lines())
        assert f"dY {s['dy_m'][i]:+7.2f} m" in text and f"dZ {s['dz_m'][i]:+7.2f} m" in text
        assert expected in text
    # The renderer prints exactly this overlay.
    assert video.render_frame(0.45).overlay == overlay_at(run_result, 0.45)
    # The run's vision status at the latest camera frame (frame 5 at 0.20 s: rejected fix).
    rejected = "run: tracking, 3 found, fix rejected by the filter"
    assert overlay_at(run_result, 0.21).vision == rejected
    assert overlay_at(run_result, 0.0).vision == "run: acquisition, 3 found, fix accepted"


@pytest.mark.parametrize("panel", [PANEL_PX, 640])
def test_swir_panel_shows_the_beacons_above_the_background(run_result, panel):
    # 800 m out in 10 km visibility by day every beacon is far above its noise (integrated
    # SNR in the hundreds), so the display's detail layer is at full scale on it: 0.4 of the
    # range, 102 grey levels, above the local scene. Asserted: 50 levels (half the detail
    # layer) above the median of a ring 3-6 panel px around it (the local scene; the panel's
    # global median depends on how much sky the camera sees, not on the beacon).
    with ApproachVideo(run_result, SCENARIO, panel_width_px=panel, visible=False) as v:
        f = v.render_frame(0.3)
    assert f.beacon_in_view.all()
    sw = f.swir.astype(float)
    h, w = sw.shape
    assert (w, h) == (panel, panel * 512 // 640)
    vv, uu = np.mgrid[0:h, 0:w]
    for u, v in f.beacon_uv_panel:
        iu, iv = int(round(u)), int(round(v))
        assert 1 <= iu < w - 1 and 1 <= iv < h - 1
        r = np.hypot(uu - u, vv - v)
        ring = np.median(sw[(r >= 3) & (r <= 6)])
        peak = sw[iv - 1 : iv + 2, iu - 1 : iu + 2].max()
        assert peak > ring + 50, (peak, ring)


def test_detected_centroids_are_marked_when_the_run_recorded_detections(run_result, video):
    f = video.render_frame(0.3)
    assert len(f.detected_uv_panel) == 3
    # The detector's centroids sit on the true images to a small fraction of a sensor pixel
    # (SNR in the hundreds); 0.5 panel px (2 sensor px at 160 px) is the rounding of a ring.
    assert np.abs(f.detected_uv_panel - f.beacon_uv_panel).max() < 0.5
    green = (f.image[..., 1] > 150) & (f.image[..., 0] < 120) & (f.image[..., 2] < 120)
    assert green[:, -PANEL_PX:].sum() > 20  # rings on the SWIR panel
    with ApproachVideo(synthetic_run(detections=False), SCENARIO, panel_width_px=PANEL_PX,
                       visible=False) as v:
        g = v.render_frame(0.3)
    assert len(g.detected_uv_panel) == 0 and g.overlay.vision == ""


def test_the_runs_own_centroids_are_ringed_when_it_recorded_them():
    """Recorded centroids (u_px, v_px, beacon_ids) are ringed as they are -- here deliberately
    off the beacons' images, so that a re-detection could not pass -- at the run's latest
    camera frame at or before the video frame."""
    plain = synthetic_run()
    base = np.array([[100.0, 200.0], [300.0, 250.0], [500.0, 260.0]])
    frames = tuple(
        dataclasses.replace(f, beacon_ids=("M1", "M2", "M3"), u_px=tuple(base[:, 0] + i),
                            v_px=tuple(base[:, 1]))
        for i, f in enumerate(plain.vision))
    run = dataclasses.replace(plain, vision=VisionLog(frames))
    with ApproachVideo(run, SCENARIO, panel_width_px=PANEL_PX, visible=False) as v:
        f = v.render_frame(0.3)  # camera frames every 0.04 s: the latest is frame 7 (0.28 s)
    # The 640×512 sensor shown on a PANEL_PX × 128 panel: both grids span the same area with
    # pixel centres at integers, so p = (u + ½) · PANEL_PX/640 − ½ (and 128/512 in v).
    uv = base + np.array([7.0, 0.0])
    expected = np.column_stack([(uv[:, 0] + 0.5) * PANEL_PX / 640 - 0.5,
                                (uv[:, 1] + 0.5) * 128 / 512 - 0.5])
    np.testing.assert_allclose(f.detected_uv_panel, expected, atol=1e-9)


def test_visible_panel_matches_the_camera(video, need):
    # The lit view is rendered by the same camera pose: sky above the horizon, ground below.
    need(video.has_visible, f"no visible panel here: {video.visible_error}")
    f = video.render_frame(0.3)
    vis = f.visible.astype(float)
    assert vis.shape == (128, PANEL_PX, 3)
    top, bottom = vis[:10].mean(axis=(0, 1)), vis[-10:].mean(axis=(0, 1))
    assert top[2] > top[1] and bottom[1] > bottom[2]  # blue sky, green grass


# -- randomness -------------------------------------------------------------------------------
def test_noise_is_reproducible_and_its_own_stream(run_result):
    def panel(seed):
        sc = Scenario(navigator="vision-ins", seed=seed)
        with ApproachVideo(run_result, sc, panel_width_px=PANEL_PX, visible=False) as v:
            return v.render_frame(0.1).swir

    assert np.array_equal(panel(3), panel(3))
    assert not np.array_equal(panel(3), panel(4))
    first = video_rng(3).random(4)
    for name, g in module_rngs(run_seed_sequence(3)).items():
        assert not np.allclose(g.random(4), first), name
    assert not np.allclose(video_rng(3, run_index=0).random(4), first)


# -- validation and the CLI -------------------------------------------------------------------
@pytest.mark.parametrize(
    "args,needle",
    [
        (["--video", "/no/such/folder/a.mp4"], "does not exist"),
        (["--video", "approach.gif"], "unsupported file type '.gif'; expected .mp4, .avi, .png"),
        (["--video", "approach"], "unsupported file type"),
        (["--video", "."], "is a directory"),
        # /proc takes no new files, even from root (for whom a chmod'ed folder is writable).
        (["--video", "/proc/approach.mp4"], "'/proc' is not writable"),
        (["--video", "a.mp4", "--video-fps", "0"], "--video-fps"),
        (["--video-fps", "5"], "--video-fps needs --video"),
    ],
)
def test_bad_video_options_exit_2_before_the_flight(args, needle, run_cli, monkeypatch):
    import autoland.sim.loop

    def no_flight(*a, **k):
        raise AssertionError("the flight ran before the video options were checked")

    monkeypatch.setattr(autoland.sim.loop, "run", no_flight)
    code, out, err = run_cli(["fly", *args])
    assert code == 2
    assert needle in err and len(err.strip().splitlines()) == 1
    assert "Traceback" not in out + err


def test_video_path_in_the_out_folder_to_be_created_is_accepted(tmp_path):
    assert check_video_path(tmp_path / "new" / "a.mp4", will_create=(tmp_path / "new",))
    with pytest.raises(VideoError, match="does not exist"):
        check_video_path(tmp_path / "new" / "a.mp4")


@pytest.mark.slow
def test_fly_video_end_to_end(tmp_path):
    # A short real approach (300 m out, GPS-denied on analytic vision fixes) to a full stop,
    # rendered at 0.5 frame/s with native 640 px panels. In a process of its own: pyrender
    # deleting one renderer ends the EGL display of every other one in the process (the
    # module's `video` fixture).
    proc = subprocess.run(
        [sys.executable, "-m", "autoland.cli", "fly", "--start-distance", "300", "--nav",
         "vision-ins", "--vision-fidelity", "analytic", "--out", "run", "--no-plot",
         "--video", "run/approach.mp4", "--video-fps", "0.5"],
        capture_output=True, text=True, timeout=300, cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    cap = cv2.VideoCapture(str(tmp_path / "run" / "approach.mp4"))
    n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    width = int(cap.get(cv2.CAP_PROP_FRAME_WIDTH))
    height = int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT))
    cap.release()
    assert abs(n - summary["sim_time_s"] * 0.5) <= 1
    assert height == 512 and width in (640, 1280)
    assert "video: run/approach.mp4" in proc.stdout
    if width == 640:  # no EGL here: the warning says so in one line
        assert "without the visible panel" in proc.stderr


def test_missing_pyrender_drops_the_visible_panel_with_one_warning(run_result, tmp_path,
                                                                   capsys, monkeypatch):
    monkeypatch.setattr(ApproachVideo, "_open_renderer",
                        lambda self: (None, "ImportError: No module named 'pyrender'"))
    path = tmp_path / "a.mp4"
    info = render_video_cli(run_result, SCENARIO, path, 5.0, quiet=True)
    err = capsys.readouterr().err
    assert info is not None and not info.visible_panel and info.width_px == 640
    warnings = [line for line in err.splitlines() if "warning" in line]
    assert len(warnings) == 1 and "pyrender" in warnings[0]
    assert cv2.VideoCapture(str(path)).get(cv2.CAP_PROP_FRAME_WIDTH) == 640
    # The library call drops it the same way and tells through `warn`.
    said = []
    render_video(run_result, SCENARIO, tmp_path / "b.mp4", 5.0, panel_width_px=PANEL_PX,
                 warn=said.append)
    assert len(said) == 1 and "SWIR panel alone" in said[0]


class _SilentWriter:
    """An OpenCV VideoWriter on a full disk: it opens, takes every frame and writes nothing."""

    def __init__(self, *args, **kwargs):
        pass

    def isOpened(self):  # noqa: N802 (OpenCV's name)
        return True

    def write(self, image):
        pass

    def release(self):
        pass


@pytest.mark.parametrize("suffix", [".mp4", ".png"])
def test_a_video_that_is_not_written_is_an_error_not_a_success(run_result, tmp_path, capsys,
                                                                monkeypatch, suffix):
    import click

    monkeypatch.setattr(cv2, "VideoWriter", _SilentWriter)
    monkeypatch.setattr(cv2, "imwrite", lambda *a, **k: False)  # what it returns on failure
    path = tmp_path / f"approach{suffix}"
    with pytest.raises(click.UsageError, match="no video") as exc:
        render_video_cli(run_result, SCENARIO, path, 5.0, quiet=True)
    assert str(path) in exc.value.format_message()
    assert "video:" not in capsys.readouterr().out  # no success line
    assert list(tmp_path.iterdir()) == []  # neither the file nor its temporary


def test_an_empty_file_from_the_writer_is_an_error(run_result, tmp_path, monkeypatch):
    class EmptyWriter(_SilentWriter):
        def __init__(self, name, *args, **kwargs):
            self.name = name

        def release(self):
            open(self.name, "wb").close()

    monkeypatch.setattr(cv2, "VideoWriter", EmptyWriter)
    with pytest.raises(VideoError, match="nothing was written"):
        with ApproachVideo(run_result, SCENARIO, panel_width_px=PANEL_PX, visible=False) as v:
            v.write(tmp_path / "approach.avi", 5.0)
    assert list(tmp_path.iterdir()) == []


class _FullDiskWriter(_SilentWriter):
    """An OpenCV VideoWriter whose file system fills after two frames: the third ``write``
    raises ENOSPC (what a writer that reported its errors would do)."""

    frames = 0

    def __init__(self, name, *args, **kwargs):
        self.name = name
        open(name, "wb").close()

    def write(self, image):
        if _FullDiskWriter.frames == 2:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        _FullDiskWriter.frames += 1
        with open(self.name, "ab") as f:
            f.write(image.tobytes()[:1000])


def test_a_full_disk_while_writing_keeps_the_run_and_exits_2_with_one_line(tmp_path, run_cli,
                                                                         monkeypatch):
    import autoland.sim.loop
    from autoland.sim.summary_schema import complete_summary

    flown = synthetic_run()
    flown = RunResult(summary=complete_summary({**flown.summary, "aircraft": "autoland-uav"}),
                      series=flown.series, vision=flown.vision)
    monkeypatch.setattr(autoland.sim.loop, "run", lambda *a, **k: flown)
    monkeypatch.setattr(ApproachVideo, "_open_renderer", lambda self: (None, "no EGL here"))
    monkeypatch.setattr(cv2, "VideoWriter", _FullDiskWriter)
    monkeypatch.setattr(_FullDiskWriter, "frames", 0)
    out = tmp_path / "run"
    code, stdout, err = run_cli(["fly", "--out", str(out), "--no-plot", "--video",
                                 str(out / "approach.mp4"), "--video-fps", "10"])
    errors = [line for line in err.splitlines() if not line.startswith("warning:")]
    assert code == 2 and len(errors) == 1, err
    assert "No space left on device" in errors[0] and "after 2 of 7 frames" in errors[0]
    assert "Traceback" not in stdout + err and "video:" not in stdout  # no success line
    # The run's own results stay; the partial video does not.
    assert json.loads((out / "summary.json").read_text())["success"] is True
    assert not list(out.glob("*.mp4")) and not list(out.glob(".*part*"))


def test_a_disk_that_fills_while_writing_is_found_after_the_frame_not_only_at_the_end(
        run_result, tmp_path, monkeypatch):
    # OpenCV's own writer does not raise when the disk is full: the free space is checked
    # after every frame, so a disk that fills at the third frame stops the video there.
    import autoland.sim.video as vmod

    real = os.statvfs
    calls = []

    def filling(folder):
        st = real(folder)
        calls.append(folder)
        if len(calls) < 3:
            return st
        return os.statvfs_result((st.f_bsize, st.f_frsize, st.f_blocks, 0, 0, st.f_files,
                                  st.f_ffree, st.f_favail, st.f_flag, st.f_namemax))

    monkeypatch.setattr(vmod.os, "statvfs", filling)
    with pytest.raises(VideoError, match="after 2 of 7 frames: No space left on device"):
        with ApproachVideo(run_result, SCENARIO, panel_width_px=PANEL_PX, visible=False) as v:
            v.write(tmp_path / "approach.mp4", 10.0)
    assert len(calls) == 3 and list(tmp_path.iterdir()) == []


def test_a_run_without_series_reports_no_video(tmp_path, capsys):
    empty = RunResult(summary={"reason": "trim failed: x"})
    assert render_video_cli(empty, SCENARIO, tmp_path / "a.mp4", 15.0) is None
    assert "no time series" in capsys.readouterr().err
    assert not (tmp_path / "a.mp4").exists()

