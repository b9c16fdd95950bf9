# Chair profile of the real ROSStuhl: Otto Bock Xeno, Curtis enAble50 controller
# (docs/xenocan.md).  Every key is optional: a missing one keeps this default.
# Format: docs/xenocan.md.  Facts marked (?) were observed, not explained.
name: xeno

# --- CAN ids and byte layouts (11-bit ids) ---
joystick_active_id: 0x081       # the id the power module obeys
joystick_redirected_id: 0x084   # the "dummy" id the joystick is moved to
joystick_tail: [0x00, 0x64, 0x00, 0x03, 0x00, 0x00]   # bytes 2..7 of synthetic joystick frames (?)
sdo_id: 0x702                   # SDO write changing the joystick's transmit id
sdo_redirect_prefix: [0x2B, 0x00, 0x30, 0x02]         # then <id low byte> 00 00 00
gear_button_id: 0x091
gear_button_payload: [0x08, 0, 0, 0, 0, 0, 0, 0]      # one press: next gear
gear_report_id: 0x092
gear_report_byte: 2             # current gear 1..max_gear, 0 = unknown yet
max_gear: 5
light_button_id: 0x161          # each frame: one light button event (layout unknown)
horn_id: 0x662
horn_byte: 1
horn_pressed_value: 0x01
battery_id: 0x7A0               # percent, voltage x 100 (int16 big-endian), charger attached
indicators_id: 0x0A2            # layout unknown: these masks on one byte are a guess (?)
indicators_byte: 0
left_blinker_mask: 0x01
right_blinker_mask: 0x02
hazard_mask: 0x04
nmt_id: 0x000
nmt_start_prefix: [0x01, 0x03, 0x01]                  # the controller (re)started
keep_alive_frames: ["672#0701000000000000", "671#0001000000000000",
                    "672#0700000000000000", "671#0000000000000000"]   # (?)
keep_alive_period: 1.0

# --- behaviour and timings (seconds) ---
autonomous_gear: 2              # held while autonomous: the velocity controller is tuned for it
allow_reverse: false            # the real chair was never reversed under autonomous control
start_stopped: true             # zero motion until set_stop(false)
command_timeout: 0.1            # an older command counts as none: zero motion (5 periods of the 50 Hz xeno/joy)
horn_release: 0.51              # a horn press ends after this long without pressed frames
gear_settle: 0.085              # no motion this long after each gear report change
gear_press_retry: 0.5           # press again when no gear report followed a press
redirect_retry: 0.1             # least time between two redirection SDOs
bus_silence_timeout: 1.0        # no frame this long: can_connected false
reconnect_period: 0.5           # between tries to reopen a failed transport
status_period: 0.1              # status callback rate
