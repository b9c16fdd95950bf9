"""The Kivy touchscreen GUI of the chair (Debian's python3-kivy 2.1).

For a seated person outdoors: white and yellow on black, large touch
targets, one section at a time (a ``ScreenManager``) under a status bar
that is always visible (battery, gear, autonomous mode, CAN link):

- **Repeat** (the first screen): the preflight's verdict as a badge (all ok /
  N failing: the first fail / no preflight running) and the chair's battery
  above the places; pick places in order from the known ones; the planned
  route (legs, reversed legs, length) is shown before Start.  The Remote
  refuses a repeat while a preflight check fails (the message bar says which).
- **Following**: shown while a goal runs: places reached of the total, the
  place driven to, the current panorama above the matched snapshot with the
  heading as an arrow, and a large STOP button (cancels the goal).
- **Teach**: type or pick place names (up front, or more while driving),
  Start recording, one big "Reached <place>" button that walks through the
  list; tapping the last chosen place ends teaching by itself (after
  ``teach_undo_s`` seconds in which Undo takes the tap back); Finish ends it
  early.
- **Single-switch scanning** (``scanning`` auto / step): a yellow frame walks
  through the big buttons of the screen; a long press selects
  (:mod:`rosstuhl_gui.switch_scan`); while a route runs any press is STOP.
- Errors appear as a readable message bar, never as a crash.

The app holds an injected :class:`rosstuhl_gui.remote.Remote`; every call
that may block runs on a worker thread and every result or Remote callback
reaches the widgets through ``Clock.schedule_once`` (Kivy widgets belong to
the main thread).  Nothing here imports rospy.  Window settings: :func:`rosstuhl_gui.kivy_setup.configure`
before importing this module.
"""
import math
import queue
import threading
import time

import numpy as np
from kivy.app import App
from kivy.clock import Clock
from kivy.graphics import Color, Line, Rectangle
from kivy.graphics.texture import Texture
from kivy.metrics import dp, sp
from kivy.uix.boxlayout import BoxLayout
from kivy.uix.button import Button
from kivy.uix.gridlayout import GridLayout
from kivy.uix.label import Label
from kivy.uix.screenmanager import NoTransition, Screen, ScreenManager
from kivy.uix.scrollview import ScrollView
from kivy.uix.textinput import TextInput
from kivy.uix.widget import Widget

from .gui_params import GuiNodeParams
from .remote import RemoteError, TeachResult
from .switch_scan import SELECT, STEP, SwitchScanner

__all__ = ["RosstuhlApp"]

BLACK = (0, 0, 0, 1)
WHITE = (1, 1, 1, 1)
YELLOW = (1, 0.85, 0, 1)
RED = (0.85, 0.05, 0.05, 1)
GREEN = (0.0, 0.55, 0.1, 1)
GREY = (0.25, 0.25, 0.25, 1)
FONT = sp(26)
BIG_FONT = sp(40)
TARGET = dp(90)          # minimum touch target height


def big_button(text, color=GREY, font=FONT, **kw):
    kw.setdefault("size_hint_y", None)
    kw.setdefault("height", TARGET)
    b = Button(text=text, font_size=font, bold=True, background_normal="", background_color=color,
               color=WHITE, **kw)
    return b


def fill_place_grid(grid, places, on_tap, **button_kw):
    """One button per place in ``grid`` (replacing what it held); returns {place: button}."""
    grid.clear_widgets()
    buttons = {}
    for p in places:
        b = big_button(p, **button_kw)
        b.bind(on_release=lambda btn, p=p: on_tap(p))
        grid.add_widget(b)
        buttons[p] = b
    return buttons


def label(text="", font=FONT, color=WHITE, **kw):
    lb = Label(text=text, font_size=font, color=color, **kw)
    lb.bind(width=lambda w, v: setattr(w, "text_size", (v, None)))
    return lb


class Filled(BoxLayout):
    """A BoxLayout with a solid background."""

    def __init__(self, rgba=BLACK, **kw):
        super().__init__(**kw)
        with self.canvas.before:
            self._color = Color(*rgba)
            self._rect = Rectangle(pos=self.pos, size=self.size)
        self.bind(pos=self._sync, size=self._sync)

    def set_color(self, rgba):
        self._color.rgba = rgba

    def _sync(self, *_):
        self._rect.pos, self._rect.size = self.pos, self.size


class StatusBar(Filled):
    def __init__(self, **kw):
        super().__init__(rgba=(0.1, 0.1, 0.1, 1), orientation="horizontal", size_hint_y=None,
                         height=dp(60), padding=dp(8), spacing=dp(16), **kw)
        self.battery = label("battery ?", halign="left")
        self.gear = label("gear ?", halign="center")
        self.mode = label("mode ?", halign="center")
        self.can = label("CAN ?", halign="right")
        for w in (self.battery, self.gear, self.mode, self.can):
            self.add_widget(w)

    def show(self, status):
        if status is None:
            self.battery.text, self.gear.text = "battery ?", "gear ?"
            self.mode.text, self.can.text = "no chair status", "CAN ?"
            self.mode.color = self.can.color = YELLOW
            return
        b = status.battery_percentage
        self.battery.text = f"battery {b} %" if b >= 0 else "battery ?"
        self.battery.color = YELLOW if 0 <= b < 20 else WHITE
        self.gear.text = f"gear {status.gear}" if status.gear else "gear ?"
        self.mode.text = "AUTONOMOUS" if status.autonomous else "user mode"
        self.mode.color = YELLOW if status.autonomous else WHITE
        self.can.text = "CAN ok" if status.can_connected else "CAN LOST"
        self.can.color = WHITE if status.can_connected else YELLOW


class MessageBar(Filled):
    def __init__(self, **kw):
        super().__init__(rgba=BLACK, size_hint_y=None, height=dp(56), padding=dp(8), **kw)
        self.text = label("", halign="left", valign="middle")
        self.add_widget(self.text)
        # A long message (a refusal with what to do) takes the lines it needs, in a smaller font.
        self.text.bind(texture_size=lambda w, size: setattr(self, "height", max(dp(56), size[1] + dp(16))))

    def show(self, text, error=False):
        self.text.font_size = FONT if len(text) < 70 else sp(20)
        self.text.text = text
        self.set_color(RED if error else BLACK)


class PreflightBadge(Filled):
    """The preflight's verdict in one line: green all ok, yellow a warning or none running, red failing."""

    def __init__(self, **kw):
        super().__init__(rgba=GREY, size_hint_y=None, height=dp(48), padding=(dp(10), dp(4)), **kw)
        self.text = label("preflight ?", font=sp(22), halign="left", valign="middle", bold=True)
        self.add_widget(self.text)
        self.level = None

    def show(self, gate, preflight):
        """``gate``: the Remote's repeat_gate(); ``preflight``: its preflight() (None: none heard)."""
        if gate is None:
            text, level = "preflight: cannot ask the Remote", "warn"
        elif preflight is None:
            text, level = "no preflight running: repeat allowed, nothing checked", "warn"
        elif gate.level == "ok":
            text, level = preflight.summary(), "ok"
        else:
            text, level = (preflight.summary() if gate.level == "fail" else gate.text), gate.level
        self.text.text, self.level = text, level
        self.set_color({"ok": GREEN, "warn": YELLOW, "fail": RED}[level])
        self.text.color = BLACK if level == "warn" else WHITE


class Picture(Widget):
    """The current panorama above the matched snapshot, the heading as an arrow over them."""

    def __init__(self, **kw):
        super().__init__(**kw)
        self._textures = [None, None]
        self.heading = 0.0
        self.bind(pos=self.redraw, size=self.redraw)

    @staticmethod
    def _texture(image):
        a = np.asarray(image)
        if a.ndim == 3:
            a = a.mean(axis=2)
        a = np.ascontiguousarray(np.clip(a, 0, 255).astype(np.uint8)[::-1])   # Kivy's origin is bottom-left
        pad = (-a.shape[1]) % 4                                                 # rows 4-byte aligned
        if pad:
            a = np.ascontiguousarray(np.pad(a, ((0, 0), (0, pad)), mode="edge"))
        t = Texture.create(size=(a.shape[1], a.shape[0]), colorfmt="luminance")
        t.blit_buffer(a.tobytes(), colorfmt="luminance", bufferfmt="ubyte")
        t.mag_filter = "nearest"
        return t

    def showing_snapshot(self):
        """Whether a matched snapshot is shown (below the current panorama)."""
        return self._textures[1] is not None

    def show(self, views):
        self._textures = [self._texture(v) if v is not None else None for v in (views.current, views.snapshot)]
        self.heading = float(views.heading)
        self.redraw()

    def redraw(self, *_):
        self.canvas.clear()
        x, y, w, h = self.x, self.y, self.width, self.height
        half = h / 2 - dp(4)
        with self.canvas:
            for k, tex in enumerate(self._textures):
                top = y + h - (k + 1) * (half + dp(4))
                if tex is None:
                    Color(0.15, 0.15, 0.15, 1)
                    Rectangle(pos=(x, top), size=(w, half))
                else:
                    Color(1, 1, 1, 1)
                    Rectangle(texture=tex, pos=(x, top), size=(w, half))
            # Heading arrow: up = straight on, + heading = turn left (counter-clockwise).
            cx, cy, r = x + w / 2, y + h / 2, min(w, h) * 0.22
            a = math.pi / 2 + self.heading
            tip = (cx + r * math.cos(a), cy + r * math.sin(a))
            Color(*YELLOW)
            Line(points=[cx, cy, *tip], width=dp(5))
            for side in (-1, 1):
                b = a + math.pi + side * 0.45
                Line(points=[*tip, tip[0] + 0.35 * r * math.cos(b), tip[1] + 0.35 * r * math.sin(b)], width=dp(5))


class RepeatScreen(Screen):
    def __init__(self, app, **kw):
        super().__init__(name="repeat", **kw)
        self.app = app
        self.itinerary = []
        self.preview = None
        outer = BoxLayout(orientation="vertical", padding=(dp(10), dp(6), dp(10), 0), spacing=dp(4))
        self.badge = PreflightBadge()
        outer.add_widget(self.badge)
        root = BoxLayout(orientation="horizontal", spacing=dp(14))
        outer.add_widget(root)
        left = BoxLayout(orientation="vertical", spacing=dp(8), size_hint_x=0.58)
        left.add_widget(label("Tap the places in order", color=YELLOW, size_hint_y=None, height=dp(40)))
        self.grid = GridLayout(cols=2, spacing=dp(10), size_hint_y=None)
        self.grid.bind(minimum_height=self.grid.setter("height"))
        self.scroll = ScrollView()
        self.scroll.add_widget(self.grid)
        left.add_widget(self.scroll)
        root.add_widget(left)
        right = BoxLayout(orientation="vertical", spacing=dp(10), size_hint_x=0.42)
        self.route = label("no places chosen", valign="top")
        self.plan = label("", color=YELLOW, valign="top", font=sp(22))
        right.add_widget(self.route)
        right.add_widget(self.plan)
        row = BoxLayout(size_hint_y=None, height=TARGET, spacing=dp(10))
        self.undo = big_button("Undo")
        self.clear = big_button("Clear")
        self.refresh = big_button("Refresh")
        self.start = big_button("START", color=GREEN, font=BIG_FONT, height=dp(120), disabled=True)
        self.undo.bind(on_release=lambda *_: self.set_itinerary(self.itinerary[:-1]))
        self.clear.bind(on_release=lambda *_: self.set_itinerary([]))
        self.refresh.bind(on_release=lambda *_: app.load_places(rescan=True))
        self.start.bind(on_release=lambda *_: app.start_follow(list(self.itinerary)))
        for b in (self.undo, self.clear, self.refresh):
            row.add_widget(b)
        right.add_widget(row)
        right.add_widget(self.start)
        root.add_widget(right)
        self.add_widget(outer)
        self.place_buttons = {}

    def scan_targets(self):
        """The big buttons in reading order, for single-switch scanning."""
        return list(self.place_buttons.values()) + [self.undo, self.clear, self.refresh, self.start]

    def show_places(self, places):
        self.place_buttons = fill_place_grid(self.grid, places, self.add_place)
        if not places:
            self.grid.add_widget(label("no places known yet: teach a route first", size_hint_y=None,
                                       height=TARGET))

    def add_place(self, place):
        if self.itinerary and self.itinerary[-1] == place:
            return
        self.set_itinerary(self.itinerary + [place])

    def set_itinerary(self, itinerary):
        self.itinerary = list(itinerary)
        self.preview = None
        self.start.disabled = True
        self.route.text = "  ->  ".join(self.itinerary) if self.itinerary else "no places chosen"
        self.plan.text = "choose at least two places" if len(self.itinerary) == 1 else ""
        if len(self.itinerary) >= 2:
            self.plan.text = "planning ..."
            self.app.plan(list(self.itinerary))

    def show_plan(self, itinerary, preview, error):
        if itinerary != self.itinerary:
            return                       # an older request
        if error:
            self.plan.text = error
            return
        self.preview = preview
        rev = len(preview.reversed_legs)
        self.plan.text = (f"{len(preview.legs)} leg(s), about {preview.length_m:.0f} m, "
                          f"{preview.snapshot_count} snapshots" + (f", {rev} driven backwards" if rev else ""))
        self.start.disabled = False


class FollowingScreen(Screen):
    def __init__(self, app, **kw):
        super().__init__(name="following", **kw)
        self.app = app
        root = BoxLayout(orientation="horizontal", padding=dp(10), spacing=dp(14))
        self.picture = Picture(size_hint_x=0.55)
        root.add_widget(self.picture)
        right = BoxLayout(orientation="vertical", spacing=dp(8), size_hint_x=0.45)
        self.count = label("starting ...", font=sp(34), color=YELLOW, size_hint_y=None, height=dp(50))
        self.target = label("", size_hint_y=None, height=dp(44))
        self.detail = label("", size_hint_y=None, height=dp(36), font=sp(18))
        self.stop = big_button("STOP", color=RED, font=sp(64), size_hint_y=1)
        self.stop.bind(on_release=lambda *_: app.cancel())
        for w in (self.count, self.target, self.detail, self.stop):
            right.add_widget(w)
        root.add_widget(right)
        self.add_widget(root)

    def scan_targets(self):
        return [self.stop]

    def start(self, places):
        self.count.text = f"0 of {len(places)} places reached"
        self.target.text = f"driving to {places[0]}" if places else "starting ..."
        self.detail.text = "waiting for the first match"
        self.stop.disabled = False
        self.stop.text = "STOP"

    def show_progress(self, p):
        self.count.text = f"{len(p.places_reached)} of {p.total} places reached"
        self.target.text = f"driving to {p.current_place}" if p.current_place else "arriving"
        where = f"snapshot {p.snapshot_index}, heading {math.degrees(p.heading):+.0f} deg, IDF {p.idf:.1f}"
        self.detail.text = p.lost_line or where
        self.detail.color = YELLOW if p.lost_line else WHITE   # the localizer doubts: slowing or stopped


class TeachScreen(Screen):
    """Choose places, start, drive, tap at each; the last chosen place ends teaching (dissertation 3.2.2).

    The places may all be chosen before Start or added while driving (the
    list grows beyond the marked ones); each change goes to the Remote
    (``choose_places``), which ends the demonstration when its last chosen
    place is marked.  Tapping the last place first holds the mark for
    ``teach_undo_s`` seconds ("saving at C in 3 s"), in which Undo takes the
    tap back and teaching goes on.
    """

    def __init__(self, app, **kw):
        super().__init__(name="teach", **kw)
        self.app = app
        self.places = []
        self.next = 0
        self.recording = False
        self.pending = None              # (place, monotonic deadline) of a held last mark
        root = BoxLayout(orientation="horizontal", padding=dp(10), spacing=dp(14))
        left = BoxLayout(orientation="vertical", spacing=dp(8), size_hint_x=0.55)
        left.add_widget(label("Name the places, start, drive, tap at each", color=YELLOW,
                              size_hint_y=None, height=dp(40), font=sp(22)))
        row = BoxLayout(size_hint_y=None, height=dp(70), spacing=dp(10))
        self.entry = TextInput(hint_text="place name", font_size=FONT, multiline=False,
                               background_color=(1, 1, 1, 1), foreground_color=(0, 0, 0, 1))
        self.entry.bind(on_text_validate=lambda *_: self.add_typed())
        self.add = big_button("Add", size_hint_x=0.35, height=dp(70))
        self.add.bind(on_release=lambda *_: self.add_typed())
        row.add_widget(self.entry)
        row.add_widget(self.add)
        left.add_widget(row)
        self.known = GridLayout(cols=3, spacing=dp(8), size_hint_y=None)
        self.known.bind(minimum_height=self.known.setter("height"))
        self.scroll = ScrollView()
        self.scroll.add_widget(self.known)
        left.add_widget(self.scroll)
        self.list = label("places: none yet", size_hint_y=None, height=dp(50), font=sp(22))
        left.add_widget(self.list)
        root.add_widget(left)
        right = BoxLayout(orientation="vertical", spacing=dp(10), size_hint_x=0.45)
        self.reached = big_button("Reached ...", color=GREEN, font=sp(34), size_hint_y=1, disabled=True,
                                  halign="center")
        self.reached.bind(width=lambda w, v: setattr(w, "text_size", (v - dp(16), None)))
        self.reached.bind(on_release=lambda *_: self.mark())
        right.add_widget(self.reached)
        row = BoxLayout(size_hint_y=None, height=TARGET, spacing=dp(8))
        self.undo = big_button("Undo", disabled=True)
        self.undo.bind(on_release=lambda *_: self.undo_last())
        self.clear = big_button("Clear")
        self.clear.bind(on_release=lambda *_: self.set_places([]))
        self.start = big_button("Start", color=GREEN, disabled=True)
        self.start.bind(on_release=lambda *_: app.start_teach())
        self.finish = big_button("Finish", color=RED, disabled=True)
        self.finish.bind(on_release=lambda *_: app.finish_teach())
        for b in (self.undo, self.clear, self.start, self.finish):
            row.add_widget(b)
        right.add_widget(row)
        root.add_widget(right)
        self.add_widget(root)
        self.known_buttons = {}

    def scan_targets(self):
        return list(self.known_buttons.values()) + [self.reached, self.undo, self.clear, self.start, self.finish]

    def show_known(self, places):
        self.known_buttons = fill_place_grid(self.known, places, self.add_place, height=dp(70), font=sp(22))

    def add_typed(self):
        name = self.entry.text.strip()
        if name:
            self.add_place(name)
        self.entry.text = ""

    def add_place(self, place):
        if self.pending is not None:
            return                       # the last tap is held: Undo first, then choose more
        if self.recording:
            if self.places[self.next:][-1:] != [place]:
                self.set_places(self.places + [place])
            return
        if place not in self.places:
            self.set_places(self.places + [place])

    def set_places(self, places):
        if self.recording:
            places = self.places[:self.next] + list(places[self.next:])
            self.app.choose_places(places[self.next:])
        self.places = list(places)
        self.refresh()

    @property
    def next_is_last(self):
        """Marking the next place ends teaching (the Remote's rule: the last of two or more chosen)."""
        return self.next == len(self.places) - 1 and len(self.places) >= 2

    def refresh(self):
        done = [f"[{p}]" for p in self.places[:self.next]]
        self.list.text = "places: " + (" ".join(done + self.places[self.next:]) or "none yet")
        self.start.disabled = self.recording or not self.places
        self.finish.disabled = not self.recording
        self.clear.disabled = self.recording
        self.undo.disabled = self.pending is None
        held = self.pending is not None
        self.undo.background_color, self.undo.color = (YELLOW, BLACK) if held else (GREY, WHITE)
        self.reached.background_color, self.reached.color = (YELLOW, BLACK) if held else (GREEN, WHITE)
        if held:                         # enabled to look like what it is, a tap does nothing now
            place, deadline = self.pending
            self.reached.text = (f"{place}: the last place\nsaving in {max(0.0, deadline - time.monotonic()):.0f}"
                                 " s\n(Undo: not there yet)")
            self.reached.disabled = False
            return
        if self.recording and self.next < len(self.places):
            last = "\n(last: ends teaching)" if self.next_is_last else ""
            self.reached.text = f"Reached {self.places[self.next]}{last}"
            self.reached.disabled = False
        else:
            self.reached.text = "Reached ..." if not self.recording else "add the next place, or Finish"
            self.reached.disabled = True

    def mark(self):
        if not self.recording or self.next >= len(self.places) or self.pending is not None:
            return
        place = self.places[self.next]
        hold = self.app.params.teach_undo_s
        if self.next_is_last and hold > 0:
            self.pending = (place, time.monotonic() + hold)
            self._tick = Clock.schedule_interval(lambda dt: self._countdown(), 0.2)
            self.refresh()
            return
        self.app.mark_place(place)

    def _countdown(self):
        if self.pending is None:
            return False
        place, deadline = self.pending
        if time.monotonic() < deadline:
            self.refresh()
            return True
        self.pending = None
        self.refresh()
        self.reached.disabled = True
        self.app.mark_place(place)
        return False

    def undo_last(self):
        """Take back the held tap on the last place: teaching goes on."""
        if self.pending is None:
            return
        place = self.pending[0]
        self.pending = None
        self._tick.cancel()
        self.refresh()
        self.app.info(f"undone: {place} not marked, teaching goes on")

    def cancel_pending(self):
        if self.pending is not None:
            self.pending = None
            self._tick.cancel()

    def marked(self, place):
        if self.next < len(self.places) and self.places[self.next] == place:
            self.next += 1
        self.refresh()

    def set_recording(self, on):
        self.recording = on
        self.cancel_pending()
        if not on:
            self.next = 0
        self.refresh()


class ScanFocus:
    """Single-switch scanning over the app: the switch's events, the highlight, the selection.

    The highlight is a thick yellow frame drawn over the root, around one of
    the current screen's ``scan_targets()`` (the tabs first), skipping
    disabled and hidden buttons.  Selecting dispatches the button's
    ``on_release``, as a tap does.  While a route runs, any press is STOP at
    once (a rider in trouble must not wait for the highlight).
    """

    def __init__(self, app, params):
        self.app = app
        self.scanner = SwitchScanner(params.scanning, params.scan_dwell, params.long_press, time.monotonic())
        self.index = 0
        self.screen = None
        self.target = None
        with app.root.canvas.after:
            self._color = Color(*YELLOW)
            self._frame = Line(rectangle=(0, 0, 0, 0), width=dp(5))
            Color(1, 1, 1, 1)
        self._event = Clock.schedule_interval(lambda dt: self.tick(), 0.05)

    def targets(self):
        screen = self.app.screens.current_screen
        tabs = [] if self.app.screens.current == "following" else [self.app.tab_repeat, self.app.tab_teach]
        return [w for w in tabs + screen.scan_targets()
                if not w.disabled and w.opacity > 0 and w.height > 1 and w.get_root_window() is not None]

    def switch(self, pressed):
        """The switch went down (True) or up (False)."""
        now = time.monotonic()
        if pressed and self.app.screens.current == "following" and not self.app.following.stop.disabled:
            self.app.cancel()                # any press while driving: STOP
            self.scanner.press(now)
            return
        self._do(self.scanner.press(now) if pressed else self.scanner.release(now))

    def tick(self):
        if self.app.screens.current != self.screen:        # a new screen: from its first button
            self.screen, self.index = self.app.screens.current, 0
            self.scanner.restart(time.monotonic())
        self._do(self.scanner.tick(time.monotonic()))
        self.draw()

    def _do(self, actions):
        for action in actions:
            targets = self.targets()
            if not targets:
                continue
            if action == STEP:
                cur = targets.index(self.target) if self.target in targets else -1
                self.index = (cur + 1) % len(targets)
                self.target = targets[self.index]
                self._scroll_to(self.target)
            elif action == SELECT and self.target in targets:
                self.target.dispatch("on_release")
        self.draw()

    def _scroll_to(self, widget):
        parent = widget.parent
        while parent is not None and parent is not self.app.root and not isinstance(parent, ScrollView):
            parent = parent.parent
        # Only a list taller than its view scrolls (scroll_to would shift a short one inside the view).
        if isinstance(parent, ScrollView) and parent.children and parent.children[0].height > parent.height:
            parent.scroll_to(widget, padding=dp(10), animate=False)

    def draw(self):
        targets = self.targets()
        if self.target not in targets:
            self.target = targets[min(self.index, len(targets) - 1)] if targets else None
        if self.target is None:
            self._frame.rectangle = (0, 0, 0, 0)
            return
        x, y = self.target.to_window(self.target.x, self.target.y)
        pad = dp(3)
        self._frame.rectangle = (x - pad, y - pad, self.target.width + 2 * pad, self.target.height + 2 * pad)

    def stop(self):
        self._event.cancel()


class RosstuhlApp(App):
    """The touchscreen app.

    Parameters
    ----------
    remote : Remote
    status_period : float
        How often the status bar asks the Remote [s].
    picture_period : float
        Refresh of the live picture while following [s].
    params : GuiNodeParams or None
        Scanning, the switch key, the teach undo time (None: the defaults).
    """

    title = "ROSStuhl"

    def __init__(self, remote, status_period=1.0, picture_period=0.2, params=None, **kw):
        super().__init__(**kw)
        self.remote = remote
        self.params = params if params is not None else GuiNodeParams()
        self.scan = None
        self.status_period, self.picture_period = status_period, picture_period
        self._closing = threading.Event()
        self._picture_event = None
        self._calls = queue.Queue()
        threading.Thread(target=self._work, daemon=True).start()
        self._own = False            # a goal of this GUI runs (its callbacks drive the screens)
        self._observing = False      # showing a route started elsewhere

    # --- building -----------------------------------------------------------------
    def build(self):
        from kivy.core.window import Window    # here, so a caller can set kivy.config first
        Window.clearcolor = BLACK
        root = Filled(orientation="vertical")
        self.status_bar = StatusBar()
        root.add_widget(self.status_bar)
        tabs = BoxLayout(size_hint_y=None, height=TARGET, spacing=dp(6), padding=(dp(6), dp(6)))
        self.tab_repeat = big_button("Repeat", height=TARGET - dp(12))
        self.tab_teach = big_button("Teach", height=TARGET - dp(12))
        self.tab_repeat.bind(on_release=lambda *_: self.show("repeat"))
        self.tab_teach.bind(on_release=lambda *_: self.show("teach"))
        tabs.add_widget(self.tab_repeat)
        tabs.add_widget(self.tab_teach)
        self.tabs = tabs
        root.add_widget(tabs)
        self.screens = ScreenManager(transition=NoTransition())
        self.repeat = RepeatScreen(self)
        self.following = FollowingScreen(self)
        self.teach = TeachScreen(self)
        for s in (self.repeat, self.following, self.teach):
            self.screens.add_widget(s)
        root.add_widget(self.screens)
        self.message = MessageBar()
        root.add_widget(self.message)
        self.show("repeat")
        self.root = root
        if self.params.scanning != "off":
            self.scan = ScanFocus(self, self.params)
        Window.bind(on_key_down=self._key_down, on_key_up=self._key_up)
        return root

    def _typing(self):
        return self.teach.entry.focus

    def _key_down(self, window, key, *_):
        if self.scan is None or key != self.params.switch_key or self._typing():
            return False
        self.scan.switch(True)
        return True

    def _key_up(self, window, key, *_):
        if self.scan is None or key != self.params.switch_key or self._typing():
            return False
        self.scan.switch(False)
        return True

    def switch(self, pressed):
        """A switch other than the keyboard (gui/switch): down (True) or up (False); on the main thread."""
        if self.scan is not None:
            self.scan.switch(bool(pressed))

    def on_start(self):
        self.load_places()
        threading.Thread(target=self._status_loop, daemon=True).start()
        if self.remote.is_following():       # e.g. the GUI restarted during a route
            self.show("following")

    def on_stop(self):
        if self.scan is not None:
            self.scan.stop()
        self._closing.set()
        self._calls.put(None)

    def show(self, name):
        self.screens.current = name
        following = name == "following"
        self.tab_repeat.disabled = self.tab_teach.disabled = following or self.teach.recording
        self.tabs.height, self.tabs.opacity = (0, 0) if following else (TARGET, 1)
        for tab, n in ((self.tab_repeat, "repeat"), (self.tab_teach, "teach")):
            tab.background_color = YELLOW if name == n else GREY
            tab.color = BLACK if name == n else WHITE
        if following and self._picture_event is None:
            self._picture_event = Clock.schedule_interval(lambda dt: self.refresh_picture(), self.picture_period)
        if not following and self._picture_event is not None:
            self._picture_event.cancel()
            self._picture_event = None

    # --- plumbing: blocking calls on a worker, results on the main thread ---------
    def run_async(self, what, fn, done=None, urgent=False):
        """Run ``fn()`` off the main thread; ``done(result)`` on it, or the error in the message bar.

        Calls run one at a time in the order they were made (a place mark
        before the Finish that follows it); ``urgent`` ones (STOP) get a
        thread of their own at once, so they never wait behind a slow call.
        """
        def work():
            try:
                result = fn()
            except RemoteError as exc:
                text = str(exc)
                Clock.schedule_once(lambda dt: self.error(text))
                return
            except Exception as exc:        # a broken Remote must not take the screen down
                text = f"{what}: unexpected {type(exc).__name__}: {exc}"
                Clock.schedule_once(lambda dt: self.error(text))
                return
            if done is not None:
                Clock.schedule_once(lambda dt: done(result))
        if urgent:
            threading.Thread(target=work, daemon=True).start()
        else:
            self._calls.put(work)

    def _work(self):
        while True:
            work = self._calls.get()
            if work is None:
                return
            work()

    def error(self, text):
        self.message.show(text, error=True)

    def info(self, text):
        self.message.show(text)

    def _status_loop(self):
        while not self._closing.is_set():
            try:
                status = self.remote.status(timeout=min(1.0, self.status_period))
            except RemoteError:
                status = None
            except Exception:
                status = None
            try:
                route = self.remote.current_route()
            except Exception:
                route = None
            try:
                notices = self.remote.take_notices()
            except Exception:
                notices = []
            try:
                preflight = (self.remote.repeat_gate(), self.remote.preflight())
            except Exception:
                preflight = (None, None)
            Clock.schedule_once(lambda dt, s=status, r=route, n=notices, p=preflight: self._tick(s, r, n, p))
            self._closing.wait(self.status_period)

    def _tick(self, status, route, notices=(), preflight=(None, None)):
        self.status_bar.show(status)
        self.repeat.badge.show(*preflight)
        self.observe(route)
        for text in notices:
            self.message.show(text, error=text.startswith("the driver took over"))

    def observe(self, route):
        """Show a route that another remote (or a script) started, so its STOP is at hand."""
        if self._own:
            return
        if route is not None:
            if self.screens.current != "following":
                self._observing = True
                self.following.start(route.places)
                self.show("following")
                self.info("following a route started elsewhere")
            if self._observing and (route.places_reached or route.snapshot_index >= 0):
                self.following.show_progress(route)
        elif self._observing:
            self._observing = False
            self.show("repeat")
            self.info("the route has ended")

    # --- actions ------------------------------------------------------------------
    def load_places(self, rescan=False):
        def done(places):
            self.repeat.show_places(places)
            self.teach.show_known(places)
        self.run_async("places", lambda: self.remote.places(rescan=rescan), done)

    def plan(self, itinerary):
        def fn():
            try:
                return itinerary, self.remote.plan(itinerary), None
            except RemoteError as exc:
                return itinerary, None, str(exc)
        self.run_async("plan", fn, lambda r: self.repeat.show_plan(*r))

    def start_follow(self, itinerary):
        self.repeat.start.disabled = True
        self._own, self._observing = True, False
        self.info(f"starting {' -> '.join(itinerary)} ...")

        def on_progress(p):
            Clock.schedule_once(lambda dt: self.following.show_progress(p))

        def on_done(result):
            Clock.schedule_once(lambda dt: self.ended(result))

        def started(preview):
            self.following.start(preview.places)
            self.show("following")
            self.info(f"following {' -> '.join(preview.places)}")

        def fail_back():
            self.repeat.start.disabled = self.repeat.preview is None

        def fn():
            try:
                return self.remote.start_follow(itinerary, on_progress=on_progress, on_done=on_done)
            except BaseException:
                Clock.schedule_once(lambda dt: setattr(self, "_own", False))
                raise
            finally:
                Clock.schedule_once(lambda dt: fail_back())
        self.run_async("follow", fn, started)

    def cancel(self):
        self.following.stop.disabled = True
        self.following.stop.text = "stopping ..."
        self.run_async("cancel", self.remote.cancel, urgent=True)

    def ended(self, result):
        self._own = False
        self.show("repeat")
        if result.success:
            self.info(f"arrived: {result.reason}")
        else:
            self.message.show(f"route ended: {result.reason}", error=result.reason != "cancelled")

    def refresh_picture(self):
        try:
            views = self.remote.views()
        except Exception as exc:
            self.error(f"picture: {exc}")
            return
        self.following.picture.show(views)

    def start_teach(self):
        places = list(self.teach.places)

        def done(session):
            self.teach.set_recording(True)
            self.show("teach")
            self.info(f"recording {session}: drive to {places[0]}")
        self.run_async("teach", lambda: self.remote.start_teach(places=places), done)

    def choose_places(self, places):
        """The places still to mark (the teach screen's list beyond the marked ones) go to the Remote."""
        places = list(places)
        self.run_async("choose places", lambda: self.remote.choose_places(places))

    def mark_place(self, place):
        self.teach.reached.disabled = True

        def done(result):
            self.teach.marked(place)
            if isinstance(result, TeachResult):        # the last chosen place: teaching has ended
                self.taught(result)
            else:
                self.info(f"marked {place}")

        def fn():
            try:
                return self.remote.mark_place(place)
            except RemoteError:
                Clock.schedule_once(lambda dt: self.teach.refresh())
                raise
        if self.teach.next_is_last:
            self.info(f"marked {place}, the last place: filtering the recording into snapshots ...")
        self.run_async("mark", fn, done)

    def taught(self, result):
        self.teach.set_recording(False)
        self.show("teach")
        self.info(f"taught {result.session}: {result.snapshot_count} snapshots, "
                  f"places {' '.join(result.places) or '-'}")
        self.load_places(rescan=True)        # the indexer has not seen the new bags yet

    def finish_teach(self):
        self.teach.cancel_pending()
        self.teach.finish.disabled = True
        self.info("finishing: filtering the recording into snapshots ...")

        def fn():
            try:
                return self.remote.stop_teach(timeout=max(self.remote.timeout, 60.0))
            except RemoteError:
                Clock.schedule_once(lambda dt: self.teach.refresh())
                raise
        self.run_async("finish", fn, self.taught)
