"""Where frames go: a pygame window, a GIF (Pillow) or an MP4 (imageio, the `video` extra)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

RECORD_FORMATS = (".gif", ".mp4")
VIDEO_EXTRA = "python -m pip install -e '.[video]'"


class VideoError(ValueError):
    """A recording cannot be made as asked; the message says why and what to do."""


def palette_indices(frame: np.ndarray, palette: np.ndarray) -> np.ndarray:
    """(H, W, 3) uint8 frame -> (H, W) uint8 indices into (P, 3) `palette`, exactly.

    Raises VideoError if a colour of the frame is not in the palette."""

    def pack(rgb):
        rgb = rgb.astype(np.uint32)
        return (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]

    keys = pack(palette)
    order = np.argsort(keys, kind="stable")
    sorted_keys = keys[order]
    packed = pack(frame)
    at = np.minimum(np.searchsorted(sorted_keys, packed), len(keys) - 1)
    if not np.array_equal(sorted_keys[at], packed):
        raise VideoError("the frame has colours outside the palette")
    return order[at].astype(np.uint8)


class GifRecorder:
    """Collects frames and writes one looping GIF on `close` (GIF cannot be appended to).

    With a `palette` holding every colour of the frames (`shepherd.viz.watch.PALETTE`) the
    GIF is lossless; frames are kept as (H, W) uint8 indices, a third of their RGB size.
    Frame times are whole centiseconds in GIF, so the rate is 100 / round(100 / fps).
    """

    def __init__(self, path: Path, fps: float, palette: np.ndarray):
        from PIL import Image  # matplotlib's dependency, so always there

        self._image = Image
        self.path, self.fps = Path(path), fps
        self.palette = np.asarray(palette, np.uint8)
        self._frames: list[np.ndarray] = []

    def write(self, frame: np.ndarray, caption: str | None = None) -> bool:
        self._frames.append(palette_indices(frame, self.palette))
        return True

    def close(self) -> None:
        if not self._frames:
            return
        flat = np.zeros((256, 3), np.uint8)
        flat[: len(self.palette)] = self.palette
        images = []
        for indices in self._frames:
            image = self._image.fromarray(indices, mode="P")
            image.putpalette(flat.ravel().tolist())
            images.append(image)
        images[0].save(
            self.path,
            save_all=True,
            append_images=images[1:],
            loop=0,
            duration=max(10, round(1000 / self.fps)),
            optimize=False,
            disposal=1,
        )
        self._frames = []


class Mp4Recorder:
    """Streams frames to an H.264 MP4 through imageio-ffmpeg; sizes are padded to even."""

    def __init__(self, path: Path, fps: float):
        try:
            import imageio.v2 as imageio
            import imageio_ffmpeg  # noqa: F401  (imageio needs it for .mp4)
        except ImportError:
            raise VideoError(
                f"recording .mp4 needs imageio and imageio-ffmpeg: {VIDEO_EXTRA}"
            ) from None
        self.path = Path(path)
        self._writer = imageio.get_writer(
            self.path, fps=fps, codec="libx264", macro_block_size=1, quality=8
        )

    def write(self, frame: np.ndarray, caption: str | None = None) -> bool:
        h, w = frame.shape[:2]
        if h % 2 or w % 2:  # yuv420p needs even sizes
            frame = np.pad(frame, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge")
        self._writer.append_data(frame)
        return True

    def close(self) -> None:
        self._writer.close()


def open_recorder(path, fps: float, palette: np.ndarray):
    """A GifRecorder or Mp4Recorder for `path` by its extension (see RECORD_FORMATS).

    Raises VideoError if the file cannot be written (checked now, by opening it: a GIF is
    written only at the end, after every step)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in RECORD_FORMATS:
        raise VideoError(
            f"cannot record {path.name!r}: the file must end in {' or '.join(RECORD_FORMATS)}"
        )
    check_writable(path)
    if suffix == ".gif":
        return GifRecorder(path, fps, palette)
    return Mp4Recorder(path, fps)


def check_writable(path: Path) -> None:
    """Raise VideoError unless `path` can be written as a file: its folder exists and is a
    folder, it is not a folder itself, and opening it for writing works (for root, whom
    permission bits do not stop, that is the only sure test). An existing file is opened
    to append, so it is left as it is; a new one is removed again."""
    where = f"cannot record to {str(path)!r}"
    if path.is_dir():
        raise VideoError(
            f"{where}: it is a folder; give a file name ending in {' or '.join(RECORD_FORMATS)}"
        )
    if not path.parent.is_dir():
        if path.parent.exists():
            raise VideoError(f"{where}: {str(path.parent)!r} is a file, not a folder")
        raise VideoError(f"{where}: folder {str(path.parent)!r} does not exist")
    existed = path.exists()
    try:
        with open(path, "ab"):
            pass
        if not existed:
            path.unlink()
    except OSError as err:
        raise VideoError(f"{where}: {err.strerror or err}") from None


class Window:
    """Shows frames in a pygame window at most `fps` per second; `write` returns False
    once the user closed the window (or pressed Escape)."""

    def __init__(self, fps: float, caption: str = "shepherd-watch"):
        import pygame

        self._pg, self.fps, self.caption = pygame, fps, caption
        self._screen = self._clock = None

    def write(self, frame: np.ndarray, caption: str | None = None) -> bool:
        pg = self._pg
        size = (frame.shape[1], frame.shape[0])
        if self._screen is None:
            pg.display.init()
            self._clock = pg.time.Clock()
        if self._screen is None or self._screen.get_size() != size:  # Shepherds came or went
            self._screen = pg.display.set_mode(size)
        for event in pg.event.get():
            if event.type == pg.QUIT or (event.type == pg.KEYDOWN and event.key == pg.K_ESCAPE):
                return False
        if caption is not None:
            pg.display.set_caption(f"{self.caption}: {caption}")
        pg.surfarray.blit_array(self._screen, np.ascontiguousarray(frame.transpose(1, 0, 2)))
        pg.display.flip()
        self._clock.tick(self.fps)
        return True

    def close(self) -> None:
        if self._screen is not None:
            self._pg.display.quit()
            self._screen = None
