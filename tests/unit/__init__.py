"""Tests in this process: functions, classes and modules on hand-made numbers, episodes in-process."""
