"""The command-line remote: ``rosrun rosstuhl_gui remote ...`` (one-shot commands and a shell).

::

    remote status                 the chair: battery, gear, mode, CAN link
    remote places                 known places (and the memories they are in, with -v)
    remote plan A B C             preview: legs, reversed legs, snapshot count, length
    remote follow A B C           follow with a progress bar; Ctrl-C cancels and waits for the stop
    remote cancel                 cancel whatever route the server follows
    remote teach --places A B C   record a demonstration, prompting at each place
    remote shell                  interactive: the same commands, tab completion, history
    remote                        = remote shell

Exit status: 0 success, 1 the system refused or failed (one line on
stderr: what failed and why), 2 a usage error.
"""
import argparse
import cmd
import math
import os
import shlex
import sys
import threading

from .remote import RemoteError, itinerary_reached
from .errors import RosstuhlGuiError

__all__ = ["main", "Shell", "build_parser"]


class UsageError(RosstuhlGuiError):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):          # one line, exit status 2, for the shell too
        raise UsageError(f"{self.prog}: {message}")


def build_parser():
    p = _Parser(prog="remote", description="Command-line remote of ROSStuhl (route following).")
    p.add_argument("--timeout", type=float, default=10.0, help="timeout of each call [s] (default 10)")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    sub.add_parser("status", help="the chair's status")
    s = sub.add_parser("places", help="known places")
    s.add_argument("-v", "--verbose", action="store_true", help="also list the memories")
    s = sub.add_parser("plan", help="preview the route through PLACES")
    s.add_argument("places", nargs="+")
    s = sub.add_parser("follow", help="follow the route through PLACES (Ctrl-C cancels)")
    s.add_argument("places", nargs="+")
    s.add_argument("--no-progress", action="store_true", help="one line per place instead of a bar")
    sub.add_parser("cancel", help="cancel the route being followed")
    s = sub.add_parser("teach", help="record a demonstration; prompts at each place")
    s.add_argument("--places", nargs="+", required=True)
    s.add_argument("--prefix", default="", help="session name prefix")
    sub.add_parser("shell", help="interactive shell (the default)")
    return p


def format_status(s):
    battery = f"{s.battery_percentage} %" if s.battery_percentage >= 0 else "unknown"
    gear = str(s.gear) if s.gear else "unknown"
    return (f"battery {battery}, gear {gear}, {'autonomous' if s.autonomous else 'user'} mode, "
            f"CAN {'connected' if s.can_connected else 'DISCONNECTED'}"
            f"{', STOPPED' if s.stopped else ''} (status {s.age_s:.1f} s old)")


def format_plan(p):
    lines = [f"route {' -> '.join(p.places)}: {len(p.legs)} leg(s), {p.snapshot_count} snapshots, "
             f"about {p.length_m:.1f} m"]
    for leg in p.legs:
        lines.append(f"  {leg.from_place} -> {leg.to_place}: {leg.memory}, {leg.snapshot_count} snapshots"
                     f"{' (reversed)' if leg.reverse else ''}")
    return "\n".join(lines)


class Commands:
    """The commands shared by the one-shot CLI and the shell."""

    def __init__(self, remote, out=sys.stdout, err=sys.stderr, input_fn=input, progress=True):
        self.remote, self.out, self.err, self.input = remote, out, err, input_fn
        self.progress = progress

    def say(self, text):
        print(text, file=self.out, flush=True)

    def status(self, args):
        self.say(format_status(self.remote.status(timeout=args.timeout)))

    def places(self, args):
        memories = self.remote.memories(rescan=True, timeout=args.timeout)
        names = sorted({p for m in memories for p in m.places})
        if not names:
            self.say("no places known yet: teach a route first (remote teach --places A B)")
        for n in names:
            self.say(n)
        if args.verbose:
            for m in memories:
                self.say(f"memory {m.name}: {m.snapshot_count} snapshots, places {' '.join(m.places) or '-'}")

    def plan(self, args):
        self.say(format_plan(self.remote.plan(args.places, timeout=args.timeout)))

    def cancel(self, args):
        result = self.remote.cancel(timeout=args.timeout)
        self.say(f"cancelled: {result.reason}" if result else "cancel sent")

    def follow(self, args):
        updates = []
        changed = threading.Event()

        def on_progress(p):
            updates.append(p)
            changed.set()

        try:
            preview = self.remote.start_follow(args.places, on_progress=on_progress, timeout=args.timeout)
        except KeyboardInterrupt:      # Ctrl-C while starting: the goal may have gone out already
            self.say("interrupted while starting: cancelling ...")
            self.remote.cancel(timeout=args.timeout)
            return 1
        self.say(format_plan(preview))
        bar = _Progress(preview.itinerary, self.out, self.progress and not getattr(args, "no_progress", False))
        try:
            while True:
                result = self.remote.wait(0.1)
                if changed.is_set():
                    changed.clear()
                    bar.update(updates[-1])
                if result is not None:
                    break
        except KeyboardInterrupt:
            bar.close()
            self.say("cancelling ...")
            result = self.remote.cancel(timeout=args.timeout)
            self.say(f"stopped: {result.reason if result else 'cancelled'}")
            return 1
        bar.close(result)
        self.say(("done: " if result.success else "failed: ") + result.reason)
        if not result.success:
            print(f"remote: follow: {result.reason}", file=self.err)
        return 0 if result.success else 1

    def teach(self, args):
        def at_place(place):
            try:
                answer = self.input(f"drive to {place!r}, then press Enter to mark it (q + Enter: finish) ")
            except EOFError:
                return False
            return answer.strip().lower() not in ("q", "quit")

        session = self.remote.start_teach(args.prefix, timeout=args.timeout)
        self.say(f"recording session {session}")
        marked = []
        try:
            for place in args.places:
                if not at_place(place):
                    break
                self.remote.mark_place(place, timeout=args.timeout)
                marked.append(place)
                self.say(f"marked {place} ({len(marked)}/{len(args.places)})")
        except KeyboardInterrupt:
            self.say("interrupted: stopping the session (what was recorded is kept)")
        finally:
            self.say("stopping: filtering the recording into snapshots ...")
            result = self.remote.stop_teach(timeout=max(args.timeout, 60.0))
        self.say(f"session {result.session}: {result.snapshot_count} snapshots, "
                 f"places {' '.join(result.places) or '-'}")

    def run(self, args):
        """Run one parsed command; returns the exit status (0 / 1)."""
        try:
            status = getattr(self, args.command)(args)
        except RemoteError as exc:
            print(f"remote: {exc}", file=self.err)
            return 1
        return status or 0


class _Progress:
    """A tqdm bar of the itinerary's places with the localization in its postfix (or plain lines)."""

    def __init__(self, places, out, bar):
        self.places, self.out, self.reached = places, out, 0
        self.bar = None
        if bar:
            from tqdm import tqdm
            self.bar = tqdm(total=len(places), unit="place", file=out, dynamic_ncols=True,
                            bar_format="{desc} |{bar}| {n_fmt}/{total_fmt} places {postfix}")
            self.bar.set_description("following")

    def update(self, p):
        n = len(p.places_reached)
        if self.bar is not None:
            self.bar.update(n - self.bar.n)
            self.bar.set_postfix_str(f"-> {p.current_place or '-'}, snapshot {p.snapshot_index}, "
                                     f"heading {math.degrees(p.heading):+.0f} deg, IDF {p.idf:.1f}")
        elif n != self.reached:
            self._say_reached(p.places_reached)
        self.reached = n

    def _say_reached(self, reached):
        """The plain line for the places of ``reached`` (the itinerary's, in order) not yet printed."""
        print(f"reached {', '.join(reached[self.reached:])} ({len(reached)}/{len(self.places)})",
              file=self.out, flush=True)

    def close(self, result=None):
        # The server may end the goal on its last place before a feedback names it: the result's list
        # of places completes the counter, so every place reached gets its line before "done".
        reached = itinerary_reached(result.places_reached, self.places) if result is not None else []
        if self.bar is not None:
            if result is not None and result.success:
                self.bar.update(len(reached) - self.bar.n)
            self.bar.close()
            self.bar = None
        elif len(reached) > self.reached:
            self._say_reached(reached)
            self.reached = len(reached)


class Shell(cmd.Cmd):
    """Interactive remote: the one-shot commands, with completion of commands and place names."""

    intro = "ROSStuhl remote: status, places, plan A B, follow A B, cancel, teach A B, quit (Tab completes)"
    prompt = "rosstuhl> "

    def __init__(self, commands, parser, history=None, stdin=None, stdout=None):
        super().__init__(stdin=stdin, stdout=stdout)
        if stdin is not None:
            self.use_rawinput = False
        self.commands, self.parser, self.history = commands, parser, history
        self._places = None
        self.last_status = 0

    def known_places(self):
        if self._places is None:
            try:
                self._places = self.commands.remote.places(rescan=True, timeout=2.0)
            except RemoteError:
                return []
        return self._places

    def _run(self, argv):
        try:
            args = self.parser.parse_args(["--timeout", str(self.commands_timeout)] + argv)
        except UsageError as exc:
            print(exc, file=self.commands.err)
            self.last_status = 2
            return
        self.last_status = self.commands.run(args)
        if args.command == "teach":
            self._places = None         # new places were taught

    commands_timeout = 10.0

    def default(self, line):
        print(f"unknown command {line.split()[0]!r}: try 'help'", file=self.commands.err)
        self.last_status = 2

    def emptyline(self):
        pass

    def _split(self, arg):
        try:
            return shlex.split(arg)
        except ValueError as exc:
            print(f"cannot parse: {exc}", file=self.commands.err)
            return None

    def do_status(self, arg):
        """status: the chair's battery, gear, mode and CAN link"""
        self._run(["status"])

    def do_places(self, arg):
        """places [-v]: known places (-v: and the memories)"""
        self._run(["places"] + (self._split(arg) or []))

    def do_plan(self, arg):
        """plan A B ...: preview the route through the places"""
        words = self._split(arg)
        if words is not None:
            self._run(["plan"] + words)

    def do_follow(self, arg):
        """follow A B ...: follow the route (Ctrl-C cancels)"""
        words = self._split(arg)
        if words is not None:
            self._run(["follow"] + words)

    def do_cancel(self, arg):
        """cancel: cancel the route being followed"""
        self._run(["cancel"])

    def do_teach(self, arg):
        """teach A B ...: record a demonstration, prompting at each place"""
        words = self._split(arg)
        if words is not None:
            self._run(["teach", "--places"] + words)

    def do_quit(self, arg):
        """quit: leave the shell (also Ctrl-D)"""
        return True

    do_EOF = do_quit

    def _complete_places(self, text, line, begidx, endidx):
        return [p for p in self.known_places() if p.startswith(text)]

    complete_plan = complete_follow = complete_teach = _complete_places

    def preloop(self):
        if self.history and self.use_rawinput:
            try:
                import readline
                readline.read_history_file(self.history)
            except (ImportError, OSError):
                pass

    def postloop(self):
        if self.history and self.use_rawinput:
            try:
                import readline
                os.makedirs(os.path.dirname(self.history), exist_ok=True)
                readline.set_history_length(1000)
                readline.write_history_file(self.history)
            except (ImportError, OSError):
                pass


def default_history():
    ros_home = os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros")
    return os.path.join(ros_home, "rosstuhl_remote_history")


def main(argv, make_remote, out=sys.stdout, err=sys.stderr, input_fn=input, stdin=None):
    """Entry point; ``make_remote(timeout)`` builds the Remote (RosRemote in the node)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except UsageError as exc:
        print(exc, file=err)
        return 2
    except SystemExit as exc:        # --help
        return int(exc.code or 0)
    if args.timeout <= 0 or not math.isfinite(args.timeout):
        print(f"remote: --timeout must be > 0, got {args.timeout}", file=err)
        return 2
    try:
        remote = make_remote(args.timeout)
    except RemoteError as exc:
        print(f"remote: {exc}", file=err)
        return 1
    try:
        commands = Commands(remote, out=out, err=err, input_fn=input_fn, progress=out.isatty())
        if args.command in (None, "shell"):
            shell = Shell(commands, parser, history=default_history(), stdin=stdin, stdout=out)
            shell.commands_timeout = args.timeout
            while True:
                try:
                    shell.cmdloop()
                    return 0
                except KeyboardInterrupt:      # Ctrl-C at the prompt: a fresh prompt, not an exit
                    print("", file=out)
                    shell.intro = None
        try:
            return commands.run(args)
        except KeyboardInterrupt:
            print("remote: interrupted", file=err)
            return 130
    finally:
        remote.close()
