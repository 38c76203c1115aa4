"""Convert (and optionally fit) every mesh under a folder to sphere files, on this machine or
on a Dask cluster.

    python3 -m uos_batch IN_DIR -o OUT_DIR [--fit N [--conservative]] [--workers K]
                         [--scheduler tcp://HOST:8786] [--timeout SECONDS] [--force]
    uos batch ...                 (the same: the command-line tool runs this module)

Each mesh IN_DIR/<sub>/<name>.<ext> becomes OUT_DIR/<sub>/<name>.ply (two meshes with the same
stem in one folder keep their extension: <name>.<ext>.ply). One task per file, through the
``uos`` module: ``read_mesh``, ``convert_mesh``, optionally ``fit_spheres``, ``write_spheres``
(which writes a temporary file and renames it into place, so no output is ever half-written).
The tasks run in a local process pool (``--workers``, default: one per CPU) or, with
``--scheduler``, on the workers of a Dask distributed cluster; there IN_DIR and OUT_DIR must be
paths every worker sees (a shared file system), and the workers need only the ``uos`` module
(this file is sent to them with the tasks).

A failed or timed-out file never stops the batch. A file whose output is newer than the input
is skipped unless ``--force``. The report (``OUT_DIR/batch_report.csv`` or ``--report``) has one
row per file: file, status (ok, failed, timeout, skipped), spheres, seconds, error; it is
rewritten (at most once a second) as rows arrive, so an interrupted batch leaves a partial report.
"""

import argparse
import csv
import io
import math
import os
import sys
import tempfile
import time
import uuid

# What uos.read_mesh reads when the module cannot say (uos.mesh_file_extensions(), see
# mesh_extensions); files with other extensions are not inputs.
MESH_EXTENSIONS = (".obj", ".off", ".ply", ".stl", ".gltf", ".glb", ".fbx", ".dae", ".3ds")
REPORT_NAME = "batch_report.csv"
COLUMNS = ("file", "status", "spheres", "seconds", "error")
EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class UsageError(Exception):
    """Bad arguments or folders: one message, exit code 2."""


# ---- The per-file task (runs in a pool process or on a Dask worker) ----------------------

def _named(message, job):
    """The error message, naming the file unless it already does."""
    message = (str(message) or "unknown error").replace(job["input"], job["file"])  # IN_DIR is known
    if job["file"] in message:
        return message
    return f"{job['file']}: {message}"


def convert_file(job):
    """Convert one mesh; never raises. ``job``: a dict made by ``plan_jobs`` (input, output,
    file, convert options, fit count and conservative, timeout, ascii, and threads: the
    library's thread limit, 0 for none, or a dict of Dask worker address to limit). Returns a report row."""
    row = {"file": job["file"], "status": "failed", "spheres": "", "seconds": 0.0, "error": ""}
    try:
        import uos  # here, so that the worker imports it (once per process, before the clock starts)
    except Exception as e:
        row["error"] = _named(f"cannot import the uos module on this worker: {e}", job)
        return row
    # The process's share of the machine's cores (a local pool of K gives each CPUs / K; a
    # Dask batch sends a share per worker address).
    threads = job.get("threads") or 0
    if isinstance(threads, dict):
        try:
            import distributed
            threads = threads.get(distributed.get_worker().address, 0)
        except Exception:  # not on a Dask worker
            threads = 0
    if hasattr(uos, "set_thread_limit"):  # a worker's older uos has none
        uos.set_thread_limit(threads)
    start = time.monotonic()
    timeout = job.get("timeout") or 0
    deadline = start + timeout if timeout > 0 else None
    late = []  # the stage the deadline passed in

    def progress(stage, fraction):
        # Returning False makes the library stop at its next check and raise uos.Cancelled:
        # the same soft timeout in a pool process and on a Dask worker, nothing to kill.
        if deadline is not None and time.monotonic() > deadline:
            late.append(stage)
            return False
        return True

    def check(stage):  # between the calls that take no progress callback
        if deadline is not None and time.monotonic() > deadline:
            late.append(stage)
            raise TimeoutError(stage)

    try:
        if job["input"].lower().endswith(".ply") and uos.is_point_cloud_ply(job["input"]):
            raise ValueError(f"{job['input']}: a point-cloud PLY (vertices, no faces), not a mesh; "
                             "convert range scans with `uos convert`")
        vertices, triangles = uos.read_mesh(job["input"])
        check("reading the mesh")
        result = uos.convert_mesh(vertices, triangles, progress=progress, **job["convert"])
        centers, radii = result.centers, result.radii
        if job.get("fit"):
            check("conversion")
            fitted = uos.fit_spheres(centers, radii, vertices, triangles, job["fit"],
                                     conservative=job.get("conservative", False), progress=progress)
            centers, radii = fitted.centers, fitted.radii
        check("fit" if job.get("fit") else "conversion")
        if len(radii) == 0:
            raise ValueError(f"{job['input']}: the conversion made no spheres")
        os.makedirs(os.path.dirname(job["output"]), exist_ok=True)
        uos.write_spheres(job["output"], centers, radii, ascii=job.get("ascii", False))
        row.update(status="ok", spheres=len(radii))
    except Exception as e:  # every failure is a row, whatever raised it
        if late:  # uos.Cancelled from the callback, or check's TimeoutError
            row.update(status="timeout", error=f"{job['file']}: over --timeout {timeout:g} s (in {late[0]})")
        else:
            row["error"] = _named(str(e) or type(e).__name__, job)
    row["seconds"] = round(time.monotonic() - start, 3)
    return row


# ---- Planning --------------------------------------------------------------------------

def mesh_extensions():
    """The module's list (one place: the library's readers); the constant where this process
    cannot import uos (a client of a cluster whose workers have it)."""
    try:
        import uos
        return tuple(e.lower() for e in uos.mesh_file_extensions())
    except (ImportError, AttributeError):
        return MESH_EXTENSIONS


def find_meshes(in_dir, out_dir, extensions):
    """Sorted paths (relative to in_dir) of the mesh files under in_dir, leaving out out_dir
    when it lies inside in_dir (its sphere PLYs are not inputs)."""
    found = []
    out_real = os.path.realpath(out_dir)
    for folder, dirs, names in os.walk(in_dir):
        dirs[:] = sorted(d for d in dirs if not d.startswith(".")
                         and os.path.realpath(os.path.join(folder, d)) != out_real)
        for name in names:
            if not name.startswith(".") and name.lower().endswith(extensions):
                found.append(os.path.relpath(os.path.join(folder, name), in_dir))
    return sorted(found)


def output_names(files):
    """{relative input: relative output}: <stem>.ply, or <name>.ply where stems collide."""
    stems = {}
    for f in files:
        stems.setdefault(os.path.splitext(f)[0].lower(), []).append(f)
    return {f: (os.path.splitext(f)[0] if len(stems[os.path.splitext(f)[0].lower()]) == 1 else f) + ".ply"
            for f in files}


def sphere_count(path):
    """The vertex count in a sphere PLY's header, or "" (a skipped file's row)."""
    try:
        with open(path, "rb") as f:
            head = f.read(4096).split(b"end_header")[0].decode("ascii", "replace")
        for line in head.splitlines():
            words = line.split()
            if words[:2] == ["element", "vertex"] and len(words) == 3:
                return int(words[2])
    except (OSError, ValueError):
        pass
    return ""


def up_to_date(src, dst):
    try:
        return os.stat(dst).st_mtime > os.stat(src).st_mtime
    except OSError:
        return False


def plan_jobs(args):
    """(every mesh's relative path, the jobs to run, the rows of the files skipped as up to date)."""
    in_dir, out_dir = os.path.abspath(args.in_dir), os.path.abspath(args.output)
    convert = {}
    for key in ("source", "resolution", "voxel_size", "min_radius", "memory_limit_gb"):
        if getattr(args, key) is not None:  # only what was given: every default is the library's
            convert[key] = getattr(args, key)
    files = find_meshes(in_dir, out_dir, mesh_extensions())
    names = output_names(files)
    jobs, skipped = [], []
    for f in files:
        job = {"file": f, "input": os.path.join(in_dir, f), "output": os.path.join(out_dir, names[f]),
               "convert": convert, "fit": args.fit, "conservative": args.conservative,
               "timeout": args.timeout, "ascii": args.ascii}
        if not args.force and up_to_date(job["input"], job["output"]):
            skipped.append({"file": f, "status": "skipped", "spheres": sphere_count(job["output"]),
                            "seconds": 0.0, "error": ""})
        else:
            jobs.append(job)
    return files, jobs, skipped


# ---- The report and the progress bar ------------------------------------------------------

def write_report(path, rows):
    """The CSV, sorted by file, through a temporary file renamed into place."""
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in sorted(rows, key=lambda r: r["file"]):
        writer.writerow({**row, "seconds": f"{row['seconds']:.3f}"})
    fd, temp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp",
                                dir=os.path.dirname(os.path.abspath(path)))
    try:
        with os.fdopen(fd, "w", newline="") as f:
            f.write(text.getvalue())
        os.replace(temp, path)
    except BaseException:
        try:
            os.unlink(temp)
        except OSError:
            pass
        raise


class Progress:
    """One line per finished file on stderr, and the report rewritten (at most once a second)."""

    def __init__(self, total, report, quiet):
        self.total, self.report, self.quiet = total, report, quiet
        self.rows, self.last_write = [], 0.0
        self.width = len(str(total))

    def add(self, row):
        self.rows.append(row)
        if not self.quiet:
            what = {"ok": f"ok {row['spheres']} spheres", "skipped": "skipped (up to date)",
                    "failed": "FAILED", "timeout": "TIMEOUT"}[row["status"]]
            line = f"[{len(self.rows):>{self.width}}/{self.total}] {row['file']} {what}"
            if row["status"] != "skipped":
                line += f" {row['seconds']:.1f} s"
            if row["error"]:
                line += f": {row['error']}"
            print(line, file=sys.stderr, flush=True)
        if time.monotonic() - self.last_write >= 1.0:
            self.flush()

    def flush(self):
        write_report(self.report, self.rows)
        self.last_write = time.monotonic()


# ---- Running the tasks ------------------------------------------------------------------

def crashed_row(job, message):
    return {"file": job["file"], "status": "failed", "spheres": "", "seconds": 0.0,
            "error": f"{job['file']}: {message}"}


def run_local(jobs, workers, progress):
    """A process pool with at most ``workers`` tasks in flight. A process that dies (a crash,
    the out-of-memory killer) breaks the pool: the tasks that were running are retried one at
    a time in a fresh pool, so only the file that kills its process fails."""
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool
    import multiprocessing

    # forkserver: the workers do not inherit the planning process's state (threads, a
    # half-initialised library), and start faster than spawn.
    context = multiprocessing.get_context("forkserver")
    # Each process takes its share of the cores: TBB's threads spin while they wait, and two
    # processes that each take both cores ran half as fast together as one alone.
    threads = max(1, (os.cpu_count() or 1) // workers) if workers > 1 else 0
    jobs = [dict(job, threads=threads) for job in jobs]
    pending, suspects = list(reversed(jobs)), []  # popped from the end: in file order
    while pending or suspects:
        alone = not pending  # the suspects of a broken pool, each in its own pool
        queue, slots = (pending, workers) if pending else ([suspects.pop()], 1)
        lost = []
        with ProcessPoolExecutor(max_workers=slots, mp_context=context) as pool:
            running = {}
            while (queue or running) and not lost:
                while queue and len(running) < slots:
                    job = queue.pop()
                    running[pool.submit(convert_file, job)] = job
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in done:
                    job = running.pop(future)
                    try:
                        progress.add(future.result())
                    except BrokenProcessPool:
                        lost.append(job)
                    except Exception as e:  # pickling trouble and the like
                        progress.add(crashed_row(job, f"{type(e).__name__}: {e}"))
            lost += running.values()
        if alone and lost:
            progress.add(crashed_row(lost[0], "the worker process died (a crash or out of memory)"))
        elif lost:
            suspects.extend(reversed(lost))


def reachable(address):
    """Fail at once, with the reason, for a TCP scheduler address nothing answers at (the client
    would retry until its timeout)."""
    import socket
    from distributed.comm import parse_address, parse_host_port
    try:
        scheme, location = parse_address(address)
        if scheme != "tcp":
            return
        host, port = parse_host_port(location)
    except (ValueError, TypeError) as e:
        raise UsageError(f"--scheduler {address}: not a scheduler address (tcp://HOST:8786): {e}")
    try:
        socket.create_connection((host, port), timeout=10).close()
    except OSError as e:
        raise UsageError(f"cannot reach the Dask scheduler at {address}: {e.strerror or e}")


def connect(address):
    """A client of the Dask scheduler at ``address``, or UsageError saying why not."""
    try:
        import cloudpickle
        import distributed
    except ImportError as e:
        raise UsageError(f"--scheduler needs Dask distributed (python3-distributed): {e}")
    reachable(address)
    try:
        client = distributed.Client(address, timeout=15)
    except Exception as e:
        raise UsageError(f"cannot reach the Dask scheduler at {address}: {type(e).__name__}: {e}")
    # By value: the workers need the uos module, not this file.
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    return client


def run_dask(jobs, client, progress):
    """One task per file on the cluster, collected as they finish."""
    import distributed

    # Workers that share a machine share its cores: each task runs with the CPUs of its host
    # over the task threads of all the workers there (a LocalCluster of 2 on 2 cores: 1).
    try:
        cpus = client.run(os.cpu_count)  # worker address -> its machine's CPUs
        workers = client.scheduler_info()["workers"]
        per_host = {}
        for address, info in workers.items():
            per_host[info["host"]] = per_host.get(info["host"], 0) + info.get("nthreads", 1)
        shares = {address: max(1, (cpus.get(address) or 1) // per_host[info["host"]])
                  for address, info in workers.items()}
    except Exception:  # an old scheduler or a worker that left: no limits
        shares = {}
    jobs = [dict(job, threads=shares) for job in jobs]
    batch = uuid.uuid4().hex[:8]  # keys unique on a scheduler that other batches share
    futures = {client.submit(convert_file, job, pure=False, retries=0, key=f"uos-batch-{batch}-{job['file']}"):
               job for job in jobs}
    for future in distributed.as_completed(futures):
        job = futures[future]
        try:
            progress.add(future.result())
        except Exception as e:  # the worker died (KilledWorker) or could not run the task
            progress.add(crashed_row(job, f"{type(e).__name__}: {e}"))
        future.release()


# ---- The command line ---------------------------------------------------------------------

def parse_args(argv, prog=None):
    p = argparse.ArgumentParser(
        prog=prog or "python3 -m uos_batch",
        description="Convert (and optionally fit) every mesh under IN_DIR to sphere files in OUT_DIR, "
                    "with a local process pool or on a Dask cluster (--scheduler).",
        epilog="Meshes: " + " ".join(mesh_extensions()) + " (point-cloud PLY files fail: use `uos convert`). "
               "IN_DIR/a/b.off becomes OUT_DIR/a/b.ply. The report (CSV: file, status, spheres, seconds, "
               "error; status ok, failed, timeout or skipped) is rewritten as files finish. Exit code: 0 when "
               "no file failed or timed out, 1 otherwise, 2 for bad arguments, 130 when interrupted. "
               "Cluster: run `dask scheduler` on one machine and `dask worker tcp://HOST:8786` on each "
               "worker (with the uos module importable there and the folders on a shared file system), "
               "then pass --scheduler tcp://HOST:8786.")
    p.add_argument("in_dir", metavar="IN_DIR", help="folder of meshes (searched recursively)")
    p.add_argument("-o", "--output", metavar="OUT_DIR", required=True, help="folder for the sphere files")
    p.add_argument("--resolution", type=int, help="voxels (rays) along the longest side (library default 128)")
    p.add_argument("--voxel-size", type=float, help="voxel size in model units (instead of --resolution)")
    p.add_argument("--source", help="mesh route: auto (default), volume, winding, vertices or raycast")
    p.add_argument("--min-radius", type=float, help="drop spheres smaller than this")
    p.add_argument("--memory-limit", dest="memory_limit_gb", type=float,
                   help="refuse a voxel size estimated to need more than this, in GB (library default 8)")
    p.add_argument("--fit", type=int, metavar="N", help="fit N spheres to each mesh's surface")
    p.add_argument("--conservative", action="store_true", help="with --fit: the spheres contain the mesh")
    p.add_argument("--workers", type=int, metavar="K", help="local pool processes (default: one per CPU), each using CPUs / K threads")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler (tcp://HOST:8786): run the tasks there, each using its host's CPUs over the "
                        "task threads of the workers on that host")
    p.add_argument("--timeout", type=float, default=600.0, metavar="SECONDS",
                   help="per-file limit (default 600; 0: none), checked whenever the library reports progress "
                        "(each stage's start and end at least), so a file can overrun by one stage")
    p.add_argument("--force", action="store_true", help="redo files whose output is newer than the input")
    p.add_argument("--report", metavar="PATH", help=f"the CSV report (default OUT_DIR/{REPORT_NAME})")
    p.add_argument("--ascii", action="store_true", help="write ascii PLY files")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
    return p, p.parse_args(argv)


def check_args(args):
    in_dir, out_dir = os.path.realpath(args.in_dir), os.path.realpath(args.output)
    if not os.path.isdir(args.in_dir):
        raise UsageError(f"{args.in_dir}: " + ("not a folder" if os.path.exists(args.in_dir) else "no such folder"))
    if in_dir == out_dir:
        raise UsageError(f"{args.output}: OUT_DIR must not be IN_DIR (sphere PLYs would overwrite PLY meshes)")
    if os.path.exists(args.output) and not os.path.isdir(args.output):
        raise UsageError(f"{args.output}: not a folder")
    if args.conservative and not args.fit:
        raise UsageError("--conservative needs --fit N")
    if args.fit is not None and args.fit < 1:
        raise UsageError(f"--fit: the sphere count must be at least 1, got {args.fit}")
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: at least 1, got {args.workers}")
    if args.workers is not None and args.scheduler:
        raise UsageError("--workers is for the local pool; the cluster's workers are the scheduler's")
    if args.resolution is not None and args.voxel_size is not None:
        raise UsageError("give --resolution or --voxel-size, not both")
    # Every option is checked here, before any file: a value the library would refuse would
    # otherwise fail every file of the batch, one by one.
    if not (math.isfinite(args.timeout) and args.timeout >= 0):
        raise UsageError(f"--timeout: 0 (none) or a finite number of seconds, got {args.timeout:g}")
    if args.resolution is not None and args.resolution < 2:
        raise UsageError(f"--resolution: at least 2, got {args.resolution}")
    if args.voxel_size is not None and not (math.isfinite(args.voxel_size) and args.voxel_size > 0):
        raise UsageError(f"--voxel-size must be a finite positive number, got {args.voxel_size:g}")
    if args.min_radius is not None and not (math.isfinite(args.min_radius) and args.min_radius >= 0):
        raise UsageError(f"--min-radius must be a finite number >= 0, got {args.min_radius:g}")
    if args.memory_limit_gb is not None and not (math.isfinite(args.memory_limit_gb) and args.memory_limit_gb > 0):
        raise UsageError(f"--memory-limit must be a finite positive number of GB, got {args.memory_limit_gb:g}")
    if args.report is not None:
        # A table, so that it can be neither a mesh being read nor a sphere file being written.
        if os.path.splitext(args.report)[1].lower() not in (".csv", ".txt"):
            raise UsageError(f"{args.report}: the report is a CSV table: its name must end in .csv or .txt")
        folder = os.path.dirname(os.path.abspath(args.report))
        if not os.path.isdir(folder) and os.path.realpath(folder) != out_dir:  # OUT_DIR is made before it
            raise UsageError(f"{args.report}: the report's folder {folder} does not exist")
    try:
        import uos
    except ImportError as e:
        if not args.scheduler:  # a cluster's client may lack it: its workers have it
            raise UsageError(f"the uos module is not importable ({e}); build the uos_python target, or pip "
                             "install the uos wheel")
    else:
        routes = [name for name, _ in uos.routes() if name != "scan"]  # the mesh routes, the library's names
        if args.source is not None and args.source not in routes:
            raise UsageError(f"--source {args.source}: not a mesh route; use one of {', '.join(routes)}")


def main(argv=None, prog=None):
    parser, args = parse_args(sys.argv[1:] if argv is None else argv, prog)
    report = None
    client = None
    try:
        check_args(args)
        if args.scheduler:
            client = connect(args.scheduler)  # before anything is made
        os.makedirs(args.output, exist_ok=True)
        report = args.report or os.path.join(args.output, REPORT_NAME)
        if os.path.isdir(report):
            raise UsageError(f"{report}: the report path is a folder")
        files, jobs, skipped = plan_jobs(args)
        progress = Progress(len(files), report, args.quiet)
        for row in skipped:
            progress.add(row)
        progress.flush()  # the report exists (and is writable) before any work
        start = time.monotonic()
        try:
            if jobs and client is not None:
                run_dask(jobs, client, progress)
            elif jobs:
                run_local(jobs, args.workers or os.cpu_count() or 1, progress)
        finally:
            progress.flush()
    except UsageError as e:
        parser.exit(EXIT_USAGE, f"{parser.prog}: error: {e}\n")
    except KeyboardInterrupt:
        print(f"{parser.prog}: interrupted" + (f"; partial report in {report}" if report else ""), file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as e:
        parser.exit(EXIT_USAGE, f"{parser.prog}: error: {e}\n")
    finally:
        if client is not None:
            client.close()
    counts = {s: sum(r["status"] == s for r in progress.rows) for s in ("ok", "skipped", "failed", "timeout")}
    if not files:  # not an error (a rerun of an emptied folder), but worth a word
        print(f"{parser.prog}: no mesh files ({' '.join(mesh_extensions())}) under {args.in_dir}", file=sys.stderr)
    elif not args.quiet:
        print(f"{parser.prog}: {len(files)} files in {time.monotonic() - start:.1f} s: {counts['ok']} ok, "
              f"{counts['skipped']} skipped, {counts['failed']} failed, {counts['timeout']} timed out; "
              f"report {report}", file=sys.stderr)
    return EXIT_FAILED if counts["failed"] or counts["timeout"] else EXIT_OK


if __name__ == "__main__":
    # Run as the importable module, so pool processes unpickle uos_batch.convert_file.
    import uos_batch
    sys.exit(uos_batch.main())
