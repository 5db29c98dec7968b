# The current simulation time.
builtin_interfaces/Time clock
