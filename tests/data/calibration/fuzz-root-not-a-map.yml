%YAML:1.0
--dtƒ&ight"Æä4-