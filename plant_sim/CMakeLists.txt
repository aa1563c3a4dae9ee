# Placeholder until the plant lands (issue: the vibratory-roller plant).
