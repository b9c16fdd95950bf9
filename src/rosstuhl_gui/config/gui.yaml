# The touchscreen GUI's parameters (gui_node, docs/gui.md "Parameters"); gui.launch loads this file
# and its fullscreen argument (bringup's gui.fullscreen) overrides fullscreen.
fullscreen: false
width: 1024
height: 600
timeout: 10.0
scanning: "off"          # single-switch scanning: off, auto or step
scan_dwell: 1.5          # [s] auto-scan: time on each button
long_press: 0.8          # [s] hold the switch this long to select
switch_key: 32           # Kivy key code of the keyboard switch (32: space)
teach_undo_s: 3.0        # [s] Undo offered after the last place is tapped (0: teaching ends at once)
