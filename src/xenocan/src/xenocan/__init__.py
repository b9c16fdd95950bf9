"""C++17 library for the CAN bus of the Otto Bock Xeno power wheelchair (Curtis enAble50 controller): frame transports (SocketCAN, UDP on loopback), the xeno protocol, Python bindings."""
