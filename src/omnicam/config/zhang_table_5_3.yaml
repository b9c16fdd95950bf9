# Scaramuzza model of the Zhang et al. (2016) synthetic catadioptric camera
# (hyperbolic mirror), dissertation Table 5.3.  The table lists the centre as
# (0, 0), an artefact of how it was printed; the blender patch renders with
# the centre in the middle of the 640 x 480 image, which is used here.
projection: scaramuzza
model: Zhang2006 catadioptric
optics: hyperbolic
orientation: upward
width: 640
height: 480
pole: [319.5, 239.5]
poly: [-70.25584688010954, 0.0, 0.0005433216164761568, 2.102936744599082e-05, -8.54310806364036e-09]
c: 1.0
d: 0.0
e: 0.0
