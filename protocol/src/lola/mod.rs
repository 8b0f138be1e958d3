//! The LoLA MessagePack codec: the 896-byte sensor message and the actuator message.
