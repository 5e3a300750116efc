# Layer 0: files written atomically, numbers as text, interruption. No project header.
vtolverify_layer(io SOURCES files.cpp interrupt.cpp names.cpp)
