# Force sensitive resistors, four cells per foot [N].
float32 l_foot_front_left
float32 l_foot_front_right
float32 l_foot_back_left
float32 l_foot_back_right
float32 r_foot_front_left
float32 r_foot_front_right
float32 r_foot_back_left
float32 r_foot_back_right
