"""Kivy window settings, applied before any Kivy widget module is imported (they open the window)."""
import os

__all__ = ["configure"]


def configure(fullscreen=False, width=1024, height=600):
    """Window size / fullscreen for the GUI; call before importing :mod:`rosstuhl_gui.gui`."""
    os.environ.setdefault("KIVY_NO_ARGS", "1")       # ROS remaps (__name:=...) are not Kivy options
    from kivy.config import Config
    Config.set("graphics", "fullscreen", "auto" if fullscreen else "0")
    Config.set("graphics", "width", str(int(width)))
    Config.set("graphics", "height", str(int(height)))
    Config.set("input", "mouse", "mouse,disable_multitouch")
    Config.set("kivy", "exit_on_escape", "0")         # a stray key must not close the chair's screen
