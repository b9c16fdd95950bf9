"""User-facing remotes of the ROSStuhl route-following server: Remote base class, interactive CLI, UDP proxy and the Kivy touch GUI."""
