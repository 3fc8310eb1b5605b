"""Writes a matrix's outputs: results.nc, profiles.nc, the tables and the figures.

Every file goes through ``swbench.files.write_atomic``: a reader never sees half a file.
"""

from __future__ import annotations

import os
from pathlib import Path

from swbench import files, results, tables
from swbench.errors import InputError
from swbench.systems import SHALLOW_WATER
from swbench.workers import die_with_parent

RESULTS, PROFILES = "results.nc", "profiles.nc"
#: the files a matrix or a report may write in its folder (``swbench.outdir.probe`` checks them first)
OUTPUT_FILES = (RESULTS, PROFILES, "summary.md", "convergence.md", "paper-table.md", "paper-table.tex", "particles.md",
                "peers.md", "summary.csv", "euler.md")
FIGURES_FOLDER = "figures"


def output_folders(figures=True):
    """The folders a matrix writes in its output folder: the run cache, and the figures'."""
    return (".cache", FIGURES_FOLDER) if figures else (".cache",)


def write_tables(ds, out_dir):
    out_dir = Path(out_dir)
    if tables.system_of_results(ds) is not SHALLOW_WATER:  # the Euler system: its own report
        texts = {"summary.md": tables.summary_markdown(ds), "euler.md": tables.euler_markdown(ds)}
        return [files.write_text(out_dir / name, text) for name, text in texts.items()]
    paper = tables.paper_frame(ds)
    texts = {
        "summary.md": tables.summary_markdown(ds),
        "convergence.md": tables.convergence_markdown(ds),
        "paper-table.md": tables.paper_markdown(ds, frame=paper),
        "paper-table.tex": tables.paper_latex(ds, frame=paper),
    }
    if len(set(tables.jitter_of(ds).values())) > 1:  # a particle study: uniform and jittered points
        texts["particles.md"] = tables.particle_markdown(ds)
    codes = tables.peer_codes(ds)
    if codes and set(map(str, ds.solver.values)) - set(codes):  # the codes people use beside swbench's own
        texts["peers.md"] = tables.peers_markdown(ds)
    return [files.write_text(out_dir / name, text) for name, text in texts.items()]


def _write_figure(name, ds, profiles, folder):
    """One figure of ``plots.FIGURES`` as PNG (to look at) and PDF (vector, for a paper); [] when
    the matrix has nothing for it."""
    from swbench import plots  # here: matplotlib's import is 0.26 s of a run without figures

    with plots.style():
        fig = plots.FIGURES[name](ds, profiles)
        if fig is None:
            return []
        try:
            return [files.write_atomic(folder / name, lambda tmp: fig.savefig(tmp, format="png", dpi=200)),
                    files.write_atomic(folder / f"{Path(name).stem}.pdf",
                                         lambda tmp: fig.savefig(tmp, format="pdf", metadata={"CreationDate": None}))]
        finally:
            plots.close(fig)


_FIGURE_DATA = {}
#: relative rendering cost of a figure (PNG + PDF, the paper matrix), for the order of the work
_FIGURE_COST = {"work-precision.png": 3, "convergence.png": 2}


def _keep_figure_data(parent, ds, profiles, folder):
    """Worker initializer: die with the matrix process (even by SIGKILL: a figure worker must not
    go on writing into a folder no lock holds), and the datasets, sent once per worker."""
    die_with_parent(parent)
    _FIGURE_DATA.update(ds=ds, profiles=profiles, folder=folder)


def _write_figure_in_worker(name):
    return _write_figure(name, _FIGURE_DATA["ds"], _FIGURE_DATA["profiles"], _FIGURE_DATA["folder"])


def write_figures(ds, profiles, out_dir, jobs=1, meanwhile=None):
    """Every figure, in ``jobs`` processes: matplotlib renders on one core, and the figures of
    the paper matrix took 9 s one after another (measured), as long as its runs. ``meanwhile``
    (a callable returning a list of paths) runs in this process while the workers draw: the
    netCDF files and tables of a matrix, 1 s of the paper matrix that otherwise waited for them
    or they for it. Returns its paths, then the figures'."""
    from swbench import plots

    folder = Path(out_dir) / FIGURES_FOLDER
    names = list(plots.FIGURES)
    if jobs <= 1:
        before = meanwhile() if meanwhile is not None else []
        return before + [path for name in names for path in _write_figure(name, ds, profiles, folder)]
    from concurrent.futures import ProcessPoolExecutor

    # the costliest first (measured: the grids of axes), so that the workers end together
    order = sorted(names, key=lambda name: -_FIGURE_COST.get(name, 1))
    with ProcessPoolExecutor(max_workers=min(jobs, len(names)), initializer=_keep_figure_data,
                             initargs=(os.getpid(), ds, profiles, folder)) as pool:
        drawn = [pool.submit(_write_figure_in_worker, name) for name in order]
        try:
            before = meanwhile() if meanwhile is not None else []
        except BaseException:
            for future in drawn:  # the results were not written: draw no figure not yet begun
                future.cancel()
            raise
        paths = dict(zip(order, (future.result() for future in drawn)))
    return before + [path for name in names for path in paths[name]]


def write_csv(ds, out_dir):
    """``summary.csv``: one row per run, the columns of ``summary.md`` (pandas ``to_csv``)."""
    frame = tables.summary_frame(ds)
    return files.write_atomic(Path(out_dir) / "summary.csv", lambda tmp: frame.to_csv(tmp, index=False))


def write_all(ds, profiles, out_dir, jobs=1, figures=True):
    """The results and profiles files, the tables and (``figures``) the figures. A results file
    already there that holds the same numbers by the same code is kept as it is, and the tables
    and figures are made with its wall times (``results.same_but_volatile``): rerunning a matrix
    whose results are committed leaves the checkout clean."""
    out_dir = Path(out_dir)
    path = out_dir / RESULTS
    def identity():
        stat = path.stat()
        return stat.st_ino, stat.st_mtime_ns

    before = identity() if path.is_file() else None
    written = [results.write_netcdf(ds, path, keep_same=True)]
    if before is not None and identity() == before:  # kept: a new file would be another inode
        ds = results.volatile_of(ds, path)

    def files_and_tables():
        return written + [results.write_netcdf(profiles, out_dir / PROFILES, keep_same=True)] + write_tables(ds, out_dir)

    return write_figures(ds, profiles, out_dir, jobs, meanwhile=files_and_tables) if figures else files_and_tables()


def report_single_run(run_path, out_dir=None, csv=False):
    """A single run's file (``swbench run --out RUN.nc``): ``RUN.png`` of depth, discharge and
    their errors against the exact solution, and with ``csv`` the profile as ``RUN.csv``."""
    run_path = Path(run_path)
    ds = results.read_dataset(run_path)
    out_dir = Path(out_dir) if out_dir else run_path.parent
    from swbench import plots

    fig = plots.single_run(ds)
    try:
        written = [files.write_atomic(out_dir / f"{run_path.stem}.png",
                                        lambda tmp: fig.savefig(tmp, format="png", dpi=110))]
    finally:
        plots.close(fig)
    if csv:
        names = ["h", "q", "z", "h_exact", "q_exact"] + (["qy", "qy_exact"] if "qy" in ds else [])
        frame = ds[names].to_dataframe().reset_index()
        written.append(files.write_atomic(out_dir / f"{run_path.stem}.csv", lambda tmp: frame.to_csv(tmp, index=False)))
    return written


def is_single_run(path):
    """A file that ``swbench run --out`` wrote: one run's profile, its solver and case in the attributes."""
    ds = results.read_dataset(path)
    return ("x" in ds.dims or "point" in ds.dims) and {"h", "q", "h_exact", "q_exact"} <= set(ds.data_vars) \
        and "case" in ds.attrs


def check_profiles_match(ds, profiles, path):
    """An ``InputError`` unless ``profiles`` (read from ``path``) holds the runs of the results
    ``ds``: the same solvers, cases and resolutions (a profiles.nc of another matrix beside a
    results file failed with a KeyError after half the outputs were written)."""
    for dim in ("solver", "case", "n"):
        ours = sorted(map(str, ds[dim].values))
        theirs = sorted(map(str, profiles[dim].values)) if dim in profiles.coords else None
        if theirs != ours:
            raise InputError(f"{str(path)!r} is not the profiles of the results beside it: its {dim} "
                             f"{', '.join(theirs) if theirs is not None else '(none)'}, the results' {', '.join(ours)}")


def report_from_file(results_path, out_dir=None, csv=False, jobs=1):
    """Tables and figures again from a results file (and the profiles beside it), no rerun; for
    a single run's file, its figure (``report_single_run``). ``csv``: the tables as CSV too."""
    results_path = Path(results_path)
    if is_single_run(results_path):
        return report_single_run(results_path, out_dir, csv)
    ds = results.read_matrix_dataset(results_path)
    out_dir = Path(out_dir) if out_dir else results_path.parent
    profiles_path = results_path.parent / PROFILES
    profiles = results.read_dataset(profiles_path) if profiles_path.is_file() else None
    if profiles is not None:
        check_profiles_match(ds, profiles, profiles_path)
    from swbench import outdir

    def tables_written():
        return write_tables(ds, out_dir) + ([write_csv(ds, out_dir)] if csv else [])

    # the figures join the folder's manifest: a later matrix removes them with the rest
    with outdir.writing(out_dir, OUTPUT_FILES, (FIGURES_FOLDER,) if profiles is not None else (), replace=False) as folder:
        if profiles is not None:
            return folder.record(write_figures(ds, profiles, out_dir, jobs, meanwhile=tables_written))
        return folder.record(tables_written())
