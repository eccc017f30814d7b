"""tools/train: burrow's policy training (issue 11, the pipe teacher). Entry point: teacher.py."""
