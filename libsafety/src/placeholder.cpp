void fg_safety_placeholder() {}
