#!/bin/sh
# Re-record the committed bag bags/reference_10hz (docs/ros.md "Bags"): the reference scenario through the
# graph at 10 Hz with mb_node (the whole MB window) and twin_node (the shipped model), into a new directory first; the old
# bag is replaced only when the graph ended with a complete verdict (exit 0).
# Usage, from the repository root:  sh bags/record_reference.sh
set -eu
TMP=bags/.recording
rm -rf "$TMP"
mkdir -p "$TMP"
AMENT_PREFIX_PATH=${AMENT_PREFIX_PATH:-$PWD/.venv} ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \
  ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-215} \
  .venv/bin/rail-safety graph --scenario scenarios/reference.yaml --bag "$TMP/reference_10hz" --rate 10 \
  --quiet --logs "$TMP/logs"
rm -rf bags/reference_10hz
mv "$TMP/reference_10hz" bags/reference_10hz
rm -rf "$TMP"
ls -l bags/reference_10hz
