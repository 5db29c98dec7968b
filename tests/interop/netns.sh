#!/bin/sh
# Runs its arguments inside a private network namespace (as root): only a
# loopback, with multicast on and 239.0.0.0/8 routed to it, so that DDS
# discovery (SPDP multicast 239.255.0.1) works between the processes inside
# and no packet can leave the machine. The host's interfaces are never touched.
# Usage: netns.sh COMMAND [ARG...]
exec unshare -n sh -c 'ip link set lo up && ip link set lo multicast on && ip route add 239.0.0.0/8 dev lo && exec "$@"' sh "$@"
