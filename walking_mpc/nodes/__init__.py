# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""ROS 2 nodes of walking_mpc; the only part of the package (with ``tools``) importing rclpy."""
import faulthandler
import os
import signal
import sys
import threading


def _program_name() -> str:
    name = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else 'node'
    return name[:-3] if name.endswith('.py') else name


def startup_error(exc: BaseException, program: str | None = None) -> str:
    """
    One line for a node that could not start.

    :param exc: The exception raised while creating the node (invalid parameters, bad paths).
    :param program: Name to prefix (default the running executable).
    :return: ``'<program>: error: <Type>: <message>'``, on one line.
    """
    text = ' '.join(str(exc).split()) or repr(exc)
    return f'{program or _program_name()}: error: {type(exc).__name__}: {text}'


#: The variable rclpy reads at ``rclpy.init`` to choose how far DDS discovery reaches.
DISCOVERY_RANGE = 'ROS_AUTOMATIC_DISCOVERY_RANGE'


def keep_discovery_local(environ=None) -> str:
    """
    Keep DDS discovery on this host unless the user asked otherwise (before ``rclpy.init``).

    Jazzy's default (``ROS_AUTOMATIC_DISCOVERY_RANGE`` unset) is SUBNET: any host on the LAN
    and domain could drive the robot (cmd_vel, plans, /clock, parameters). An unset or empty
    variable becomes ``LOCALHOST``; any value the user set (``SUBNET``, ``SYSTEM_DEFAULT``,
    ``OFF``, ``LOCALHOST``), or the older ``ROS_LOCALHOST_ONLY``, is left as it is.

    :param environ: The environment to change (default ``os.environ``).
    :return: The range in force afterwards (``'LOCALHOST-ONLY (ROS_LOCALHOST_ONLY)'`` when the
        older variable decides).
    """
    env = os.environ if environ is None else environ
    if env.get(DISCOVERY_RANGE, ''):
        return env[DISCOVERY_RANGE]
    if env.get('ROS_LOCALHOST_ONLY', '') in ('0', '1'):
        return f"ROS_LOCALHOST_ONLY={env['ROS_LOCALHOST_ONLY']}"
    env[DISCOVERY_RANGE] = 'LOCALHOST'
    return 'LOCALHOST'


#: Fast DDS XML of the nodes (``config/``): readers free each payload once taken.
FASTDDS_PROFILES = 'fastdds_profiles.xml'
_PROFILE_VARIABLES = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE',
                      'RMW_FASTRTPS_USE_QOS_FROM_XML')


def bound_reader_memory(environ=None) -> str | None:
    """
    Have Fast DDS free each received payload (before ``rclpy.init``), unless the user chose.

    rmw_fastrtps' default history memory (PREALLOCATED_WITH_REALLOC) keeps the largest payload
    a reader ever received, for reuse: one refused 16 MB ``footsteps`` message (the size is
    checked on the CDR bytes, but Fast DDS has reassembled them by then) left +15.8 MiB in
    the generator for good. ``config/fastdds_profiles.xml`` makes the readers DYNAMIC (+0.7
    MiB measured) and keeps rmw's writer defaults. Applied (``FASTRTPS_DEFAULT_PROFILES_FILE``
    and ``RMW_FASTRTPS_USE_QOS_FROM_XML=1``) only when none of :data:`_PROFILE_VARIABLES` is
    set and the RMW is Fast DDS (the default): a user's own XML always wins.

    :param environ: The environment to change (default ``os.environ``).
    :return: The profiles file set, or None (left as it was).
    """
    from walking_mpc.exceptions import ConfigError
    from walking_mpc.params import find_config

    env = os.environ if environ is None else environ
    if any(env.get(name, '') for name in _PROFILE_VARIABLES):
        return None
    if env.get('RMW_IMPLEMENTATION', '') not in ('', 'rmw_fastrtps_cpp',
                                                 'rmw_fastrtps_dynamic_cpp'):
        return None
    try:
        path = find_config(FASTDDS_PROFILES)
    except ConfigError:
        return None
    env['FASTRTPS_DEFAULT_PROFILES_FILE'] = path
    env['RMW_FASTRTPS_USE_QOS_FROM_XML'] = '1'
    return path


#: glibc's ``M_MMAP_THRESHOLD`` parameter of ``mallopt`` and the fixed value the nodes use.
_M_MMAP_THRESHOLD, MMAP_THRESHOLD = -3, 128 * 1024


def return_large_blocks() -> bool:
    """
    Give blocks of 128 KiB or more back to the system when they are freed (glibc).

    glibc serves large blocks with ``mmap`` and returns them at ``free``, but raises that
    threshold to the size of the largest block freed (up to 32 MiB): after one oversized
    message (a refused 16 MB plan) every later buffer of that size comes from the heap and its
    memory stays with the process (measured: +31 MB kept, 16 MB of it the message's own
    buffers). A fixed threshold keeps the dynamic raise off.

    :return: Whether it was set (False off glibc).
    """
    import ctypes
    try:
        libc = ctypes.CDLL('libc.so.6')
        return bool(libc.mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD))
    except (OSError, AttributeError):
        return False


def spin_node(factory, args=None) -> None:
    """
    Run a node until shutdown, in the Jazzy form, guarded.

    ``rclpy.init``, create the node, guard it (:func:`walking_mpc.nodes.guard.guard_node`: a
    malformed parameter request is refused with a reason, an exception in any callback is
    logged, counted, reported on ``/diagnostics`` and survived), then spin. SIGINT and SIGTERM
    never raise ``KeyboardInterrupt``: a Python handler records them and rclpy's own handler
    (which chains to it) shuts the context down, which ends the spin; signals arriving during
    the clean-up (closing a bag) are recorded, and after it SIGINT and SIGTERM are ignored
    until the process exits (Python's finalisation would otherwise reset them to the default
    and a late Ctrl-C would kill the process with -2), so a double Ctrl-C exits cleanly with
    status 0; call it from the ``main()`` of a process. The node is destroyed and rclpy shut
    down in every case.

    A start-up error (invalid parameters or arguments, a file not found, an output that cannot
    be created) prints one line on stderr, without a traceback, and exits with status 1.

    DDS discovery stays on this host unless the user set ``ROS_AUTOMATIC_DISCOVERY_RANGE``
    (:func:`keep_discovery_local`, before ``rclpy.init``); Fast DDS readers free each payload
    unless the user gave Fast DDS profiles (:func:`bound_reader_memory`).

    :param factory: Callable returning the node (its class).
    :param args: ROS command-line arguments (default ``sys.argv``).
    :raises SystemExit: With status 1 after a start-up error.
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    from walking_mpc.nodes.guard import guard_node, spin_guarded

    signals = []
    _catch_signals(signals)
    node = None
    executor = None
    failed = None
    try:
        keep_discovery_local()
        bound_reader_memory()
        return_large_blocks()
        rclpy.init(args=args)
        executor = SingleThreadedExecutor()
        node = factory()
        if not signals:
            guard = guard_node(node)
            executor.add_node(node)
            spin_guarded(executor, guard)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception as exc:            # noqa: B902 -- any start-up error: one clear line
        if not signals:                 # not a side effect of an interrupted start-up
            failed = exc
    finally:
        if executor is not None:
            executor.shutdown(timeout_sec=1.0)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        _ignore_signals()   # the interpreter's finalisation would reset them to SIG_DFL
    if failed is not None:
        print(startup_error(failed), file=sys.stderr, flush=True)
        raise SystemExit(1)


def _catch_signals(caught: list) -> None:
    """
    Record SIGINT/SIGTERM in ``caught`` instead of raising (rclpy chains to this).

    SIGUSR1 dumps every thread's Python stack on stderr (``faulthandler``): what a process
    that does not stop is doing.
    """
    if threading.current_thread() is threading.main_thread():
        faulthandler.register(signal.SIGUSR1, all_threads=True)
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, lambda signum, frame: caught.append(signum))


def _ignore_signals() -> None:
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)
