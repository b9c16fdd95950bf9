"""Base system of the ROSStuhl smart wheelchair: xeno interface, stop multiplexer, velocity controller, wheel odometry and a simulated chair."""
