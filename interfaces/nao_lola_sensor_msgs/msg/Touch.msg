# Head touch sensors (pressed = true).
bool head_front
bool head_middle
bool head_rear
