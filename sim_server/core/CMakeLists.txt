# owned by the core work; filled in as it lands
