#!/usr/bin/env python3
"""Runs an exported play.py against a stand-in for the robot's Python console client.

The stand-in keeps the body's 15 joint angles, reports them in degrees as HrpsysConfigurator's
getJointAngles does, and on loadPattern moves to the pattern's last line (checking its lines are
one 5 ms cycle apart). Passes when play.play(robot) makes the calls sequence.txt lists, in its
order, and when, with the robot moved away from a pattern's start, it refuses before loading it.
Usage: play_script.py EXPORT_FOLDER
"""
import importlib.util
import math
import os
import sys


def load_pattern_lines(path):
    with open(path) as f:
        return [[float(x) for x in line.split()] for line in f if line.strip()]


class SeqService:
    def __init__(self, robot):
        self.robot = robot

    def loadPattern(self, basename, tm):
        lines = load_pattern_lines(basename + ".pos")
        for a, b in zip(lines, lines[1:]):
            if abs(b[0] - a[0] - 0.005) > 1e-9:
                raise AssertionError("%s: lines %.6f s apart, not one 5 ms cycle" % (basename, b[0] - a[0]))
        self.robot.calls.append("pattern " + os.path.basename(basename))
        self.robot.body = lines[-1][1:]

    def waitInterpolation(self):
        pass

    def waitInterpolationOfGroup(self, group):
        pass


class Robot:
    def __init__(self, start):
        self.body = list(start)
        self.calls = []
        self.seq_svc = SeqService(self)

    def getJointAngles(self):
        return [math.degrees(q) for q in self.body] + [0.0] * 8  # the hands' joints after the body's

    def setHandWidth(self, hand, width, tm):
        self.calls.append("hands %s=%gmm" % (hand, width))


def expected_calls(folder):
    calls = []
    with open(os.path.join(folder, "sequence.txt")) as f:
        for line in f:
            if line.startswith("#"):
                continue
            fields = line.split()
            calls.extend(["pattern " + fields[2]] if fields[1] == "pattern" else ["hands " + h for h in fields[2:-1]])
    return calls


def main():
    folder = sys.argv[1]
    spec = importlib.util.spec_from_file_location("play", os.path.join(folder, "play.py"))
    play = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(play)
    first = sorted(f for f in os.listdir(folder) if f.endswith(".pos"))[0]
    start = load_pattern_lines(os.path.join(folder, first))[0][1:]

    robot = Robot(start)
    play.play(robot)
    if robot.calls != expected_calls(folder):
        sys.exit("FAIL: calls\n  %s\nnot as sequence.txt\n  %s" % (robot.calls, expected_calls(folder)))
    print("played in order:", ", ".join(robot.calls))

    away = Robot(start)
    away.body[3] += 0.05  # RARM_JOINT0, 0.05 rad off the start
    try:
        play.play(away)
        sys.exit("FAIL: played from 0.05 rad away from the start")
    except RuntimeError as e:
        if away.calls:
            sys.exit("FAIL: moved before refusing: %s" % away.calls)
        print("refused:", e)
    print("PASS")


if __name__ == "__main__":
    main()
