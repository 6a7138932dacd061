xof 0303txt 0032
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
Frame f {
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
