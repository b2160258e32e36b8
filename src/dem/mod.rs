//! The bonded-particle discrete element model (Scholtès & Donzé 2013; Yade's JCFpm).
