# A span of time: seconds and nanoseconds.
int32 sec
uint32 nanosec
