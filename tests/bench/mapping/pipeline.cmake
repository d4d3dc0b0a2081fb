# Pipeline figure driver(s).
