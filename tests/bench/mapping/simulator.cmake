# Simulator figure driver(s).
