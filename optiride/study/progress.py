"""How a run's progress reaches the person running it.

``ProgressStream`` wraps the output stream of ``optiride run``. Progress (one report
per generation) is shown

* on a terminal: as one live line drawn by tqdm: generation of the budget with a bar,
  evaluations, front size, the best of each objective, hypervolume, the elapsed time
  and tqdm's ETA. The line starts when the session's first generation has finished, so
  its clock, rate and ETA leave out that generation's kernel compile time (tqdm's
  average rate over the generations since). For a wall-clock budget the ETA is the
  time left of it. Any other message is printed above the live line (``tqdm.write``);
* off a terminal (a log file, a pipe): as ordinary lines, at most one every
  ``every_gens`` generations unless ``every_s`` seconds have passed since the last one,
  and always the last generation of the budget. With ``every_gens`` None it is chosen
  so that a budget of n generations prints about ``TARGET_LINES`` lines (a 1000
  generation run: 40).

run.log always receives every line (``optiride.study.run.RunLog``).
"""

from __future__ import annotations

import io
import os
import sys
import time

TARGET_LINES = 40
DEFAULT_EVERY_S = 60.0
#: The live line's layout (tqdm's bar_format): the description holds our fields.
BAR_FORMAT = "gen {n_fmt}/{total_fmt} |{bar:12}| {desc}  [{elapsed}<{remaining}]"
BAR_FORMAT_OPEN = "gen {n_fmt} {desc}  [{elapsed}]"


#: Size of the terminal when it does not say (a pseudo-terminal of size 0 x 0, where
#: tqdm would hide its line): columns, lines.
DEFAULT_SIZE = (120, 24)


def _size(stream):
    """The terminal's (columns, lines), each ``DEFAULT_SIZE``'s when it does not say."""
    try:
        size = os.get_terminal_size(stream.fileno())
        cols, rows = size.columns, size.lines
    except (AttributeError, OSError, ValueError, io.UnsupportedOperation):
        cols = rows = 0
    return (cols if cols > 0 else DEFAULT_SIZE[0]), (rows if rows > 0 else DEFAULT_SIZE[1])


class ProgressStream:
    """A text stream for ``RunLog`` that shows progress (module docstring).

    stream: the underlying stream (default stdout); every_gens: generations between
    lines off a terminal (None: about TARGET_LINES over the budget, or 10 for a time
    budget); every_s [s]: the longest silence off a terminal; tty: force terminal
    behaviour (None: ``stream.isatty()``); clock: seconds (for tests)."""

    def __init__(self, stream=None, every_gens=None, every_s=DEFAULT_EVERY_S, tty=None,
                 clock=time.monotonic):
        self.stream = sys.stdout if stream is None else stream
        self.every_gens = every_gens
        self.every_s = float(every_s)
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(isatty and isatty()) if tty is None else bool(tty)
        self.clock = clock
        self.bar = None
        self.last_gen = None
        self.last_t = None

    # the text-stream interface RunLog prints through
    def write(self, text):
        if self.bar is not None and text.strip():
            if self.bar.total is not None and self.bar.n >= self.bar.total:
                self.close()                         # the budget is done: the line stays
            else:
                from tqdm import tqdm

                tqdm.write(text.rstrip("\n"), file=self.stream)   # above the live line
                return len(text)
        return self.stream.write(text)

    def flush(self):
        self.stream.flush()

    def close(self):
        """End the live line (it stays on the terminal as the last state)."""
        if self.bar is not None:
            bar, self.bar = self.bar, None
            try:
                bar.close()
            except (OSError, ValueError):   # the terminal is gone: as signals.Console,
                bar.disable = True          # console output is dropped, run.log has it

    def _step(self, n_gen):
        if self.every_gens is not None:
            return max(1, int(self.every_gens))
        return max(1, -(-int(n_gen) // TARGET_LINES)) if n_gen else 10

    def show(self, line, generation, n_gen=None, fields=None):
        """Show the progress of ``generation`` (of ``n_gen`` if known), or not: ``line``
        off a terminal; on one, the live line with ``fields`` (the text after the
        generation, or a function that makes it; default ``line``). Returns whether
        anything was written."""
        if self.tty:
            if callable(fields):
                fields = fields()
            self._live(generation, n_gen, line if fields is None else fields)
            return True
        now = self.clock()
        due = (self.last_gen is None or generation - self.last_gen >= self._step(n_gen)
               or now - self.last_t >= self.every_s
               or (n_gen is not None and generation >= n_gen))
        if due:
            self.stream.write(line + "\n")
            self.stream.flush()
            self.last_gen, self.last_t = generation, now
        return due

    def _live(self, generation, n_gen, text):
        from tqdm import tqdm

        if self.bar is None:           # from the end of the session's first generation
            cols, rows = _size(self.stream)
            self.bar = tqdm(total=n_gen, initial=generation, file=self.stream,
                            bar_format=BAR_FORMAT if n_gen else BAR_FORMAT_OPEN,
                            smoothing=0, mininterval=0.0, ncols=cols, nrows=rows,
                            leave=True, ascii=" #")
        self.bar.n = generation        # tqdm's rate: (n - initial) / its elapsed time
        self.bar.set_description_str(text, refresh=False)
        self.bar.refresh()
        if n_gen is not None and generation >= n_gen:
            self.close()
