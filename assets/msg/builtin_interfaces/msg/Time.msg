# Time as seconds and nanoseconds since an epoch (the simulated clock in the twin).
int32 sec
uint32 nanosec
